"""Layout of the flat float64 parameter vector that describes one material.

Kernels receive a material as a 1D float64 array ``mat`` (several materials:
rows of a 2D array).  The meaning of each slot is fixed here, in one place;
no other module uses a bare index.  Tables (tabulated loading curves and
unloading sound speeds) are stored after the header and located by an
offset/length pair in the header.

Slots ``P1 .. P8`` hold the parameters of the loading curve; each curve module
of :mod:`soilshock.materials.eos` says which it uses (and the value of
``EOS_KIND`` that selects it, its ``CODE``).  The unloading and strength slots
below are filled by :mod:`~soilshock.materials.unloading` and
:mod:`~soilshock.materials.strength`, whose kind codes are listed here because
kernels throughout compare with them.
"""

# --- header slots -----------------------------------------------------------
EOS_KIND = 0
RHO0 = 1          # reference (initial) density, kg/m^3
P1 = 2
P2 = 3
P3 = 4
P4 = 5
P5 = 6
P6 = 7
P7 = 8
P8 = 9
UNLOAD_KIND = 10
UNLOAD_C0 = 11    # unloading sound speed at the reference state, m/s
UNLOAD_GAMMA = 12  # exponent of the Murnaghan unloading branch
P_CUT = 13        # tension cut-off pressure, Pa (-inf: none)
STRENGTH_KIND = 14
SHEAR_MODULUS = 15  # Pa
YIELD0 = 16       # Mises yield stress / Grigoryan cohesion b, Pa
YIELD_SLOPE = 17  # Grigoryan k (-)
YIELD_CAP = 18    # upper bound of Y(p), Pa (+inf: none)
RHO_MAX = 19      # largest admissible density (Hugoniot limit), kg/m^3 (+inf: none)
TAB_LOAD_OFF = 20  # offset of the loading table (rho_i, p_i, dp/drho_i), 3*n values
TAB_LOAD_N = 21
TAB_UNLOAD_OFF = 22  # offset of the unloading speed table (rho*_i, C_i), 2*n values
TAB_UNLOAD_N = 23
HEADER = 24

# --- unloading and strength kinds (EOS kinds: the CODE of each materials/eos module)
UNLOAD_REVERSIBLE = 0  # unloading follows the loading curve
UNLOAD_LINEAR = 1      # p = p* + C_u^2 (rho - rho*)
UNLOAD_MURNAGHAN = 2   # p = p* + rho* C_u^2 / g ((rho/rho*)^g - 1)

STRENGTH_NONE = 0       # fluid: mu = 0
STRENGTH_ELASTIC = 1    # elastic, no yield
STRENGTH_MISES = 2      # perfectly plastic, constant Y
STRENGTH_GRIGORYAN = 3  # Y(p) = min(cap, b + k p), pressure dependent

#: A stand-in for "no bound" that numba kernels handle like any float.
NO_BOUND = 1.0e300
