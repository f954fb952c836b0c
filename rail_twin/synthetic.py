"""A synthetic world of the paper's shape for tests, the benchmark and the docs' figures.

NOT a physical model: known smooth functions of the 16 twin inputs (rail_twin.features)
with correlated Gaussian noise, shaped so that DF_EN straddles 1 like the paper's
family (Paper 3.1: DF_EN between about 0.6 and 1.6). Inputs are drawn in the paper's
ranges (Paper 2.1: tare 20-36 t, outer wagons <= 90 t, middle wagon <= 60 t and the
lightest, bogie spacing 5-20 m, radius 150-300 m, target speed 20-40 km/h); the LCFs are
drawn in 100-600 kN. Every figure computed from it in docs/twin.md says so.
"""
from __future__ import annotations

import numpy as np

from .features import INPUT_NAMES, N_OUTPUTS, WHEELS

BUFFER_PROJECTION_M = 0.62   # only shapes the synthetic length over buffers

# noise standard deviations: Y/Q (-), dQ/Q (-), SumY (kN); and the shared fraction of noise
NOISE_YQ, NOISE_DQQ, NOISE_SUMY = 0.04, 0.02, 4.0
NOISE_SHARED = 0.6


def sample_inputs(n: int, rng: np.random.Generator) -> np.ndarray:
    """(n, 16) inputs in the order of features.INPUT_NAMES."""
    cols: dict[str, np.ndarray] = {}
    masses = {}
    for v in (20, 22, 21):          # the outer wagons first: the middle one is the lightest
        tare = rng.uniform(20.0, 36.0, n)
        cap = 90.0 if v != 21 else np.minimum(60.0, np.minimum(masses[20], masses[22]))
        payload = rng.uniform(0.0, 1.0, n) * np.maximum(cap - tare, 0.0)
        spacing = rng.uniform(5.0, 20.0, n)
        overhang = rng.uniform(1.5, np.minimum(1.5 + 0.15 * spacing, 4.0))
        masses[v] = tare + payload
        cols[f"tare_t_v{v}"] = tare
        cols[f"payload_t_v{v}"] = payload
        cols[f"bogie_spacing_m_v{v}"] = spacing
        cols[f"length_over_buffers_m_v{v}"] = spacing + 2 * overhang + 2 * BUFFER_PROJECTION_M
    cols["curve_radius_m"] = rng.uniform(150.0, 300.0, n)
    cols["target_speed_kmh"] = rng.uniform(20.0, 40.0, n)
    front = rng.uniform(100.0, 600.0, n)
    cols["lcf_front_kN"] = front
    cols["lcf_rear_kN"] = front * rng.uniform(0.85, 1.15, n)
    return np.stack([cols[name] for name in INPUT_NAMES], axis=1)


def true_outputs(X: np.ndarray) -> np.ndarray:
    """(n, 20) noise-free outputs: Y/Q of 8 wheels, dQ/Q of 8 wheels, SumY (kN) of 4 wheelsets."""
    c = {name: X[:, i] for i, name in enumerate(INPUT_NAMES)}
    mass = c["tare_t_v21"] + c["payload_t_v21"]
    lcf = 0.5 * (c["lcf_front_kN"] + c["lcf_rear_kN"])
    lob_ratio = 0.5 * (c["length_over_buffers_m_v20"] + c["length_over_buffers_m_v22"]) / c["length_over_buffers_m_v21"]
    # lateral push of the compressive force on the middle wagon (grows with LCF, end throw, 1/R)
    push = (lcf / 400.0) * (190.0 / c["curve_radius_m"]) ** 0.7 * lob_ratio ** 0.5 \
        * (c["bogie_spacing_m_v21"] / 12.0) ** 0.3 / (mass / 40.0) ** 0.8
    speed = c["target_speed_kmh"] / 30.0
    Y = np.empty((len(X), N_OUTPUTS))
    for k, w in enumerate(WHEELS):
        ws, side = int(w[1]), w[2]
        lead = 1.0 if ws in (1, 3) else 0.65
        outer = 1.0 if side == "L" else 0.55
        Y[:, k] = 0.2 + 0.45 * lead * outer * push * (1.0 + 0.15 * np.sin(2.0 * speed + ws)) \
            + 0.05 * np.tanh(push - 1.0)
        Y[:, 8 + k] = 0.1 + 0.25 * lead * push ** 1.2 * (1.1 - 0.2 * speed * (side == "R"))
    P0_kN = mass * 9.80665 / 4.0
    for i in range(4):
        lead = 1.0 if i in (0, 2) else 0.6
        Y[:, 16 + i] = 0.85 * (10.0 + P0_kN / 3.0) * (0.3 + 0.38 * lead * push * (1.0 + 0.1 * speed))
    return Y


def noise_correlation() -> np.ndarray:
    """(20, 20) correlation of the synthetic noise: a shared component per output group."""
    R = np.eye(N_OUTPUTS)
    for g in (range(0, 8), range(8, 16), range(16, 20)):
        for a in g:
            for b in g:
                if a != b:
                    R[a, b] = NOISE_SHARED
    R[np.ix_(range(0, 8), range(16, 20))] = R[np.ix_(range(16, 20), range(0, 8))] = 0.5 * NOISE_SHARED
    return R


def noise_std() -> np.ndarray:
    return np.array([NOISE_YQ] * 8 + [NOISE_DQQ] * 8 + [NOISE_SUMY] * 4)


def synthetic_dataset(n: int, seed: int = 0, noise: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """(X (n, 16), Y (n, 20)) of the synthetic world, reproducible from ``seed``."""
    rng = np.random.default_rng(seed)
    X = sample_inputs(n, rng)
    Y = true_outputs(X)
    if noise:
        Lc = np.linalg.cholesky(noise_correlation())
        Y = Y + (rng.standard_normal((n, N_OUTPUTS)) @ Lc.T) * noise_std()
        Y[:, :8] = np.abs(Y[:, :8])     # the indexes are magnitudes
        Y[:, 16:] = np.abs(Y[:, 16:])
    return X, Y


def write_campaign_dataset(directory, n: int, seed: int = 0, name: str = "synthetic",
                           mb_status: dict[int, str] | None = None) -> None:
    """Write the synthetic world as a campaign directory through rail_campaign's writer.

    ``_campaign/meta.json`` and ``spec.yaml`` by ``rail_campaign.dataset.prepare_dir`` (a spec
    named ``name`` with ``n`` samples and ``seed``: its fingerprint, the git commit of this
    tree), then one part per sample by ``write_part`` (the full campaign schema).
    ``mb_status`` maps sample indexes to another MB status (e.g. a flange climb
    "diverged: a wheel left the contact tables ..."): those rows get no MB indexes.
    """
    from pathlib import Path

    from rail_campaign.dataset import prepare_dir, write_part
    from rail_campaign.schema import empty_row
    from rail_campaign.spec import parse_spec

    from .dataset import input_columns, target_columns
    from .features import ratios

    X, Y = synthetic_dataset(n, seed)
    R = ratios(Y, X)
    d = Path(directory)
    spec = parse_spec({"name": name, "samples": n, "seed": seed, "regime": "P", "stages": ["ltd", "mb"],
                       "description": "synthetic world of rail_twin.synthetic (not physics)"})
    meta = prepare_dir(d, spec)
    for i in range(n):
        row = empty_row()
        status = (mb_status or {}).get(i, "ok (stopped)")
        row.update({"sample_id": f"{name}-P-{i:04d}", "index": i, "campaign": name, "status": "ok",
                    "spec_fingerprint": meta["fingerprint"], "valid": True, "mb_status": status,
                    "regime": "P", "wagon_source": "random"})
        row.update({c: float(v) for c, v in zip(input_columns(), X[i])})
        if status.startswith("ok"):
            row.update({"mb_df_n": R[i, 0], "mb_df_ph": R[i, 1], "mb_df_en": R[i, 2],
                        "mb_en_derailed": bool(R[i, 2] > 1.0)})
            row.update({c: float(v) for c, v in zip(target_columns(), Y[i])})
        write_part(d, row)
