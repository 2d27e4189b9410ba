"""The one-line help and example of the study's commands, for ``cosim --help`` (the
``cosim.command_help`` entry point: read without importing the commands themselves)."""

COMMANDS = {
    "report": {"help": "run the paper's controller comparison, write tables and figures",
               "example": "cosim report --cases quick -o reports/quick"},
    "plan": {"help": "plan a path through a roundabout (no simulation)",
             "example": "cosim plan --traffic left --png plan.png"},
}
