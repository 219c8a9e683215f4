"""Shared test helpers: reference kinematics (direct Table 1 / Eq. 31 products), closed
random states for the dynamics tests, a reduced wrist plant for the controller tests."""
