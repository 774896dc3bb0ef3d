"""etg-drake: the extended trajectory generator of Pająk (2021) on a Drake youBot.

The paper's math lives in :mod:`etg_drake.model` as pure numpy functions;
parameters in :mod:`etg_drake.params`.
"""

__version__ = "0.1.0"
