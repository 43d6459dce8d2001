"""The version of flexdyn, in a leaf module: the modules that print it import it from here, not from the package."""

__version__ = "0.1.0"
