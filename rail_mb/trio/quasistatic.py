"""Quasi-static estimates that the MB model is checked against (docs/mb.md, validation).

Twist: the wheel-load change of one wagon on a track twist from its roll stiffness chain
(docs/mb.md, "Quasi-static twist estimate"). Roll angles are "right side up" [rad]; the rail
height difference h_i (right above left, extra to the untwisted track) under wheelset i gives
the track roll alpha_i = h_i / b. Per wheelset the rail-to-frame roll stiffness is the series

    K_w = 1 / (1/(2 k_p d^2) + 1/(k_pv b^2/4) + 1/(2 k_H b^2/4))

(axlebox springs of tangent stiffness k_p at +-d, track panel of vertical stiffness k_pv,
Hertz contact of tangent stiffness k_H per wheel), between frame and half-carbody the side
bearers K_s = 2 k_sb s^2 (at +-s; the centre bowl is a point), between the two halves the
carbody bushing K_t = GJ / bogie spacing. Equilibrium of the two frames f and halves c:

    sum_(i in bogie) K_w (alpha_i - alpha_f) + K_s (alpha_c - alpha_f) = 0
    K_s (alpha_f - alpha_c) + K_t (alpha_c' - alpha_c) = 0

and the wheel-load change of the right wheel of wheelset i (the left one is its negative)

    dQ_R,i = K_w (alpha_i - alpha_f) / b  -  g (m_w h_w alpha_i + (m_f h_f alpha_f + m_h h_h alpha_c)/2) / b

the second term being the lateral load transfer of the bodies that lean with the roll
(weight at its height, moment about the rail plane, half a bogie's bodies per wheelset).
Lenoir friction is not in the estimate (it stiffens the chain while the surfaces stick).
"""
from __future__ import annotations

import numpy as np

from rail_core.units import G0

from .model import TrioModel, spring_compression
from .state import _contact_z


def contact_tangent_stiffness(model: TrioModel, wheel_load: float) -> float:
    """Tangent vertical stiffness [N/m] of one wheel's contact at ``wheel_load`` [N] (centred wheelset)."""
    dF = 0.02 * wheel_load
    z1 = _contact_z(model, 2.0 * (wheel_load - dF))
    z2 = _contact_z(model, 2.0 * (wheel_load + dF))
    return 2.0 * dF / abs(z2 - z1)


def twist_roll_stiffnesses(model: TrioModel, wagon: int = 0) -> dict[str, float]:
    """The roll stiffnesses K_w, K_s, K_t [N m/rad] of the twist estimate (module docstring)."""
    y, tk = model.params["y25"], model.params["track_mb"]
    g = model.wagons[wagon]
    b = float(tk["rail_lateral_spacing"])
    k1, k2 = float(y["primary_k1"]), float(y["primary_k2"])
    dknee = float(y["primary_knee_load"]) / k1
    kp = k1 if spring_compression(g.axlebox_load, k1, k2, dknee) <= dknee else k2
    d = 0.5 * float(y["axlebox_spacing"])
    kpv = float(tk["panel_k_vertical"])
    kh = contact_tangent_stiffness(model, g.wheel_load)
    Kw = 1.0 / (1.0 / (2.0 * kp * d * d) + 1.0 / (kpv * b * b / 4.0) + 1.0 / (2.0 * kh * b * b / 4.0))
    s = 0.5 * float(y["side_bearer_spacing"])
    Ks = 2.0 * float(y["side_bearer_stiffness"]) * s * s
    Kt = float(model.params["trio"]["carbody_torsional_rigidity"]) / g.spec.bogie_spacing_m
    return {"K_w": Kw, "K_s": Ks, "K_t": Kt, "k_p": kp, "k_H": kh, "b": b}


def twist_wheel_load_change(model: TrioModel, h: np.ndarray, wagon: int = 0) -> np.ndarray:
    """dQ_R [N] of the right wheels of the wagon's 4 wheelsets (the left ones are -dQ_R) for
    rail height differences ``h`` (..., 4) [m, right above left] under them (module docstring)."""
    k = twist_roll_stiffnesses(model, wagon)
    Kw, Ks, Kt, b = k["K_w"], k["K_s"], k["K_t"], k["b"]
    alpha = np.asarray(h, dtype=float) / b
    # unknowns: alpha_f1, alpha_f2, alpha_c1, alpha_c2 (bogie 1 = wheelsets 1, 2)
    A = np.array([[-(2.0 * Kw + Ks), 0.0, Ks, 0.0],
                  [0.0, -(2.0 * Kw + Ks), 0.0, Ks],
                  [Ks, 0.0, -(Ks + Kt), Kt],
                  [0.0, Ks, Kt, -(Ks + Kt)]])
    rhs = np.zeros(alpha.shape[:-1] + (4,))
    rhs[..., 0] = -Kw * (alpha[..., 0] + alpha[..., 1])
    rhs[..., 1] = -Kw * (alpha[..., 2] + alpha[..., 3])
    sol = np.linalg.solve(A, rhs[..., None])[..., 0]
    af = np.repeat(sol[..., :2], 2, axis=-1)
    ac = np.repeat(sol[..., 2:], 2, axis=-1)
    y = model.params["y25"]
    g = model.wagons[wagon]
    m_w, m_f = float(y["wheelset_mass"]), float(y["frame_mass"])
    h_w, h_f, h_c = model.contact.model.R0, float(y["frame_cog_height"]), g.cog_height
    grav = G0 * (m_w * h_w * alpha + 0.5 * (m_f * h_f * af + g.half_mass * h_c * ac)) / b
    return Kw * (alpha - af) / b - grav
