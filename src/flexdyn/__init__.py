"""flexdyn: static and dynamic analysis of flexure-hinge (compliant) mechanisms with damping.

The layers, from the bottom up (each imports only those before it):

``units``, ``materials``
    quantities with units at the edges, SI floats inside; sourced material presets
``hinges``
    notch flexure hinges: profiles h(x), compliance by quadrature, published closed forms, strength
``vibration``
    single-degree-of-freedom facts: frequencies, damping, log decrement, free response, added mass
``mechanism``
    the description of a planar mechanism (TOML), validated, in SI units
``prb``, ``fem``
    pseudo-rigid-body and finite-element models of a mechanism, with the same result types
``identify``
    frequency and damping from measured free decay, with uncertainty
``compare``, ``report``, ``cli``
    comparison of methods, figures, HTML report, command line
"""

__version__ = "0.1.0"
