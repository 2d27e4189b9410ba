"""A diagram with inports and outports exported as an FMI 2.0 co-simulation FMU, hosted
in Python by pythonfmu: ``interface`` (export time: port sizes, parameters, the
self-contained diagram), ``host`` (run time: the diagram stepped inside the FMU), ``fmu``
(the pythonfmu script and the build). See docs/subsystems.md."""
