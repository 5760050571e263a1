"""The paper's figures, tables and verdicts in one command (``rimless paper``)."""
