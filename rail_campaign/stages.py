"""Per-sample stages of a campaign, each a function ``stage(ctx) -> columns`` (docs/campaign.md 4).

Data flows like the paper's flow chart: LTD -> IRS 40421 (all PLCF options) -> optional
LCF sources -> MB trio -> twin. A stage that is requested but whose library is not there
yet raises :class:`StageUnavailable`; the sample records ``<stage>_status = "skipped:
<reason>"`` and null columns, never made-up values. The MB and twin stages plug in here
through :data:`MB_PROVIDER` and :data:`TWIN_PROVIDER` (module, function) once those
libraries land.
"""
from __future__ import annotations

import dataclasses
import importlib
from functools import lru_cache
from typing import Any, Callable, Mapping

import numpy as np

from rail_core.config import Params, load_params
from rail_core.scenario import Scenario
from rail_core.units import KN

from rail_assess.plcf_table import PLCF_OPTIONS, PLCFUnavailable, plcf_detail_for_wagon
from rail_assess.irs_verdict import assess_irs

from .schema import WHEELS, WHEELSETS

# (module, function) of the MB trio and twin stages; each function takes the StageContext
# and returns {"yq_1R": ..., "dqq_1R": ..., "sumy_1_kN": ..., "df_n": ..., "df_ph": ..., "df_en": ...}
# (plus "df_en_std", "p_derail" for the twin): see docs/campaign.md 4.
MB_PROVIDER: tuple[str, str] = ("rail_campaign.mb_stage", "run_trio")
TWIN_PROVIDER: tuple[str, str] = ("rail_campaign.twin_stage", "predict_indexes")


class StageUnavailable(RuntimeError):
    """A requested stage whose library is not available (reported as skipped)."""


@lru_cache(maxsize=1)
def campaign_params() -> Params:
    """Runner parameters of ``rail_campaign/data/campaign.yaml``."""
    return load_params("rail_campaign", "campaign.yaml")


@dataclasses.dataclass
class StageContext:
    """What the stages of one sample share: inputs, options, and the results so far."""

    scenario: Scenario
    overrides: Mapping[str, Mapping[str, Any]]
    solve_position: bool = True
    plcf_option: str = "paper"
    options: Mapping[str, Any] = dataclasses.field(default_factory=dict)   # the task's options
    ltd: Any = None                    # rail_ltd LTDResult of the combined run
    row: dict = dataclasses.field(default_factory=dict)


def ltd_stage(ctx: StageContext) -> dict[str, Any]:
    """The LTD run (traction cut and emergency brake at the same instant, Paper 2.1)."""
    from rail_ltd.run import run_scenario

    res = run_scenario(ctx.scenario, ctx.overrides, solve_position=ctx.solve_position)
    ctx.ltd = res
    s = res.summary()
    return {"ltd_status": s["status"], "lcf_front_kN": s["lcf_front_kN"], "lcf_rear_kN": s["lcf_rear_kN"],
            "lcf_peak_kN": s["lcf_peak_kN"], "lcf_peak_t_s": s["lcf_peak_t_s"], "lcf_peak_side": s["lcf_peak_side"],
            "peak_position_error_m": s["peak_position_error_m"], "initial_position_m": s["initial_position_m"],
            "rootfind_iterations": s["rootfind_iterations"], "rootfind_converged": s["rootfind_converged"],
            "speed_at_brake_kmh": s["speed_at_brake_kmh"], "stopping_distance_m": s["stopping_distance_m"],
            "t_traction_cut_s": s["t_traction_cut_s"], "t_brake_s": s["t_brake_s"],
            "total_mass_t": s["total_mass_t"], "ltd_wall_s": s["wall_s"]}


def irs_stage(ctx: StageContext) -> dict[str, Any]:
    """DF_IRS of the middle wagon (Paper eq. 4) under every PLCF option; an unavailable one stays null."""
    m = ctx.scenario.train.middle_vehicle
    lcf = {f"c{m - 1:02d}": ctx.ltd.lcf(m - 1), f"c{m:02d}": ctx.ltd.lcf(m)}
    out: dict[str, Any] = {}
    for o in PLCF_OPTIONS:
        if o == "mb" and ctx.plcf_option != "mb":       # one MB S-curve run per wagon: only when asked for
            out.update({f"plcf_{o}_kN": None, f"df_irs_{o}": None, f"irs_derailed_{o}": None,
                        f"plcf_{o}_note": "unavailable: not requested (spec plcf_option: mb runs the MB "
                                          "S-curve test of each sample's middle wagon)"})
            continue
        try:
            d = plcf_detail_for_wagon(ctx.scenario.trio[1], ctx.scenario.track.curve_radius_m, option=o)
        except PLCFUnavailable as exc:
            out.update({f"plcf_{o}_kN": None, f"df_irs_{o}": None, f"irs_derailed_{o}": None,
                        f"plcf_{o}_note": f"unavailable: {exc}"})
            continue
        v = assess_irs(lcf, d.plcf_N, plcf_branch=d.branch)
        out.update({f"plcf_{o}_kN": d.plcf_N / KN, f"df_irs_{o}": v.df_irs, f"irs_derailed_{o}": bool(v.derailed),
                    f"plcf_{o}_note": d.branch if d.payload_fraction is None
                    else f"{d.branch} (payload fraction {d.payload_fraction:.3f})"})
    o = ctx.plcf_option
    out.update({"plcf_option": o, "df_irs": out[f"df_irs_{o}"], "irs_derailed": out[f"irs_derailed_{o}"]})
    return out


def lcf_sources_stage(ctx: StageContext) -> dict[str, Any]:
    """The LCF of the traction cut alone and of the brake alone (``--lcf-sources``).

    One more run from the same initial position with the brake command delayed by
    ``lcf_sources_brake_delay`` after the cut: the cut-alone LCF is the peak compression
    of couplings (middle - 1, middle) between cut and brake command, the brake-alone LCF
    the peak after the command (docs/campaign.md 4).
    """
    from rail_ltd.run import run_scenario

    delay = float(campaign_params()["lcf_sources_brake_delay"])
    sc = ctx.scenario.with_operation(brake_delay_s=delay, initial_position_m=float(ctx.ltd.initial_position_m))
    r = run_scenario(sc, ctx.overrides, solve_position=False)
    m = sc.train.middle_vehicle
    f = r.coupling_force[:, [m - 2, m - 1]]
    t = r.t
    cut = (t >= r.t_cut) & (t < r.t_brake)
    brk = t >= r.t_brake

    def peak(mask: np.ndarray, j: int) -> float | None:
        return float(max(0.0, -f[mask, j].min())) / KN if mask.any() else None

    return {"lcf_sources_status": "ok" if r.status == "standstill" else f"ok ({r.status})",
            "lcf_cut_front_kN": peak(cut, 0), "lcf_cut_rear_kN": peak(cut, 1),
            "lcf_brake_front_kN": peak(brk, 0), "lcf_brake_rear_kN": peak(brk, 1)}


def _provider(spec: tuple[str, str], stage: str) -> Callable[[StageContext], Mapping[str, Any]]:
    mod_name, fn_name = spec
    try:
        mod = importlib.import_module(mod_name)
    except ImportError as exc:
        raise StageUnavailable(f"{stage} stage needs {mod_name}.{fn_name}, not available yet ({exc})") from None
    fn = getattr(mod, fn_name, None)
    if fn is None:
        raise StageUnavailable(f"{stage} stage needs {mod_name}.{fn_name}, which {mod_name} does not define")
    return fn


def _index_columns(prefix: str, res: Mapping[str, Any]) -> dict[str, Any]:
    keys = ([f"yq_{w}" for w in WHEELS] + [f"dqq_{w}" for w in WHEELS] + [f"sumy_{i}_kN" for i in WHEELSETS]
            + ["df_n", "df_ph", "df_en"])
    out = {f"{prefix}_{k}": (None if res.get(k) is None else float(res[k])) for k in keys}
    df_en = out[f"{prefix}_df_en"]
    out[f"{prefix}_en_derailed"] = None if df_en is None else bool(df_en > 1.0)
    return out


def mb_stage(ctx: StageContext) -> dict[str, Any]:
    """The MB trio run: the 20 indexes and DF_N, DF_Ph, DF_EN of the middle wagon."""
    fn = _provider(MB_PROVIDER, "MB")
    try:
        res = fn(ctx)
    except Exception as exc:  # noqa: BLE001 - an MB run that stops (flange climb) is a result
        if type(exc).__name__ == "MBStopped":
            return {"mb_status": str(exc)}
        raise
    out = _index_columns("mb", res)
    st = res.get("status")
    out.update({"mb_status": "ok" if st in (None, "ok", "standstill") else f"ok ({st})", "mb_wall_s": res.get("wall_s")})
    return out


def twin_stage(ctx: StageContext) -> dict[str, Any]:
    """The digital twin's prediction of the same indexes from the LTD outputs."""
    fn = _provider(TWIN_PROVIDER, "twin")
    res = fn(ctx)
    out = _index_columns("twin", res)
    n_out = int(res.get("n_out_of_range") or 0)
    flagged = res.get("out_of_range")
    if isinstance(flagged, str):
        n_out = len([f for f in flagged.split(",") if f])
    out.update({"twin_status": "ok" if n_out == 0 else f"ok (extrapolated: {n_out} inputs outside the training range)",
                "twin_df_en_std": res.get("df_en_std"), "twin_p_derail": res.get("p_derail"),
                "twin_out_of_range": flagged if isinstance(flagged, str) else None})
    return out
