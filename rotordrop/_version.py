"""The package's version, in a module of its own: every module that states it (the results,
the report, the command's ``--version``) imports it from here, not from the package's
``__init__``, which imports them back."""

__version__ = "0.1.0"
