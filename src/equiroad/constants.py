"""Constants that several layers share, defined once.

Only numbers and names live here, so every layer may import it (it imports nothing).
"""

__all__ = [
    "FADE_S",
    "LOOPS",
    "PAPER_DT_S",
    "SETTLE_S",
    "STANDARD_GRAVITY_M_S2",
]

#: Standard gravity (m/s^2), ISO 80000-3 / CGPM 1901.
STANDARD_GRAVITY_M_S2 = 9.80665
#: Start of a record (s) that estimators need to settle and metrics leave out.
SETTLE_S = 1.0
#: Length (s) of the half-cosine fades at the ends of a simulated road (start and end
#: at rest) and of the drift-removed preliminary excitation's fade-in.
FADE_S = 1.0
#: The Virtual RPC loop variants: the paper's (explicit) and the algebraic-loop-free one.
LOOPS: tuple[str, ...] = ("explicit", "implicit")
#: The paper's Table 2 gains.
PAPER_KP, PAPER_KI, PAPER_KD = 25.0, 0.0, 0.194
#: The paper's internal step (s).
PAPER_DT_S = 1e-5
