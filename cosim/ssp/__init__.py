"""SSP 1.0 (System Structure and Parameterization): ``model`` (the .ssd as dataclasses, XML
both ways, XSD validation), ``export`` (a diagram of FMU blocks -> .ssp), ``importer``
(.ssp -> a diagram of ``fmu`` blocks), ``cli`` (``cosim ssp export|import``). See
docs/ssp.md."""
