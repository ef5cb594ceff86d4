"""The interface layer: the ``slung`` command (``cli``), figures (``plots``) and
``slung reproduce``'s report (``report``). Top of the stack: nothing imports it but itself.
Kept light: ``slung --help`` imports no numerics."""
