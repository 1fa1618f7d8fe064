"""Particle contact models behind one interface (base.py), registered by the case's model name.

    base.py        the interface ContactModel, the registry, the periodic box, state checks, "none"
    neighbours.py  cell lists, Verlet pair lists, periodic images, the Verlet skin (Numba)
    repulsion.py   "thesis": the short-range repulsion of thesis eqs 12-13 and its kernels
    hertz.py       "hertz": the matched Hertz contact of the CFD-DEM reference and its kernels
"""
from . import hertz, repulsion  # noqa: F401  (register the models)
from .base import CONTACT_MODELS, ContactModel, NoContact, make_contact_model, register  # noqa: F401
from .hertz import HertzContact  # noqa: F401
from .repulsion import ThesisRepulsion  # noqa: F401
