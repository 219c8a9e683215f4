"""Hang guards for tests of "refused at once" behaviour.

They are not speed goals (those live in ``tawex bench``): the machines are shared and a test
process can wait seconds for a core. A guard only catches a command that walks or allocates
towards the impossible instead of refusing up front, which takes minutes or never ends.
"""

HANG_GUARD_S = 60.0
"""Wall-time bound of a refused command, in process or as a console process [s]."""

API_GUARD_S = 5.0
"""Wall-time bound of a refused API call (no model build, no process start) [s]."""
