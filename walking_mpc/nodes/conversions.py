"""
Former home of the message conventions, kept as a re-export of :mod:`walking_mpc.nodes.msgs`.

New code imports from :mod:`walking_mpc.nodes.msgs` (or its modules).
"""
from walking_mpc.nodes.msgs import *  # noqa: F401,F403
from walking_mpc.nodes.msgs import __all__  # noqa: F401
