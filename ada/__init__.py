"""ada: learn planning operator libraries from natural language (Ada, Wong et al., ICLR 2024)."""

__version__ = "0.1.0"
