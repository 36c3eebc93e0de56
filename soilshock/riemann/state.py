"""Named slots of the decay-problem state and result vectors.

Kernels exchange small float64 arrays; these are their layouts (the only
place the indices are written down).

A side state ``q`` (face frame: normal ``n`` pointing from left to right):

=========  ==============================================================
RHO        density rho [kg/m^3]
U          normal velocity u [m/s]
V          tangential velocity v [m/s]
S          normal stress-deviator component s_nn [Pa] (sigma = s - p)
TAU        shear stress tau = sigma_nt [Pa]
RHO_STAR   compaction memory rho* (largest density reached) [kg/m^3]
=========  ==============================================================

The result ``out`` of every solver:

=========  ==============================================================
U          contact velocity (left edge of a gap if the media separate)
SIGMA      normal stress Sigma on the contact [Pa]
V, T       tangential velocity and shear stress on the contact, (2.14)
R_L, R_R   densities next to the contact, left and right (zones II, IV)
U_R        contact velocity of the right medium (= U unless separated)
WL_HEAD    speed of the front of the left wave (u1 - a1, or shock speed)
WL_TAIL    speed of the back of the left wave
WR_HEAD    speed of the front of the right wave (u2 + a2, or shock speed)
WR_TAIL    speed of the back of the right wave
FLAG       0 regular; 1 the media separate (tension cut-off);
           -1 the iteration failed (the result is the last iterate)
ITER       iterations used
=========  ==============================================================
"""


from ..kernel import unmanaged

RHO = 0
U = 1
V = 2
S = 3
TAU = 4
RHO_STAR = 5
NQ = 6

OUT_U = 0
OUT_SIGMA = 1
OUT_V = 2
OUT_T = 3
OUT_RL = 4
OUT_RR = 5
OUT_UR = 6
OUT_WL_HEAD = 7
OUT_WL_TAIL = 8
OUT_WR_HEAD = 9
OUT_WR_TAIL = 10
OUT_FLAG = 11
OUT_ITER = 12
NOUT = 13

FLAG_OK = 0
FLAG_SEPARATED = 1
FLAG_FAILED = -1


@unmanaged
def store_result(out, U, sigma, V, T, RL, RR, UR, wl_head, wl_tail, wr_head, wr_tail, flag, iterations):
    """Write a decay's result into ``out`` (the one place its layout is filled)."""
    out[OUT_U] = U
    out[OUT_SIGMA] = sigma
    out[OUT_V] = V
    out[OUT_T] = T
    out[OUT_RL] = RL
    out[OUT_RR] = RR
    out[OUT_UR] = UR
    out[OUT_WL_HEAD] = wl_head
    out[OUT_WL_TAIL] = wl_tail
    out[OUT_WR_HEAD] = wr_head
    out[OUT_WR_TAIL] = wr_tail
    out[OUT_FLAG] = flag
    out[OUT_ITER] = iterations
