"""twin_node: the digital twin on the running train (docs/twin.md "twin_node").

While a run streams ``/ltd/couplings`` the node keeps the running peak LCF
(compression magnitude, LCF = max(0, -force)) of every coupling; the couplings
m-1 and m of the middle vehicle m (vehicle 21 for the default train: couplings
20 and 21) give the twin inputs ``lcf_front_kN`` and ``lcf_rear_kN``, the other
14 come from a ``/scenario`` (parsed once per message; the recent valid ones are
kept by id, see "Scenarios" below). The subscription callback only updates the
peaks (a vectorised running minimum of the forces, no allocation); a wall-clock
timer at ``publish_rate_hz`` runs the deterministic twin
(:meth:`rail_twin.twin.Twin.predict_one`, ~20 us) when a peak changed and
publishes ``/twin/indexes``; P(derail) (GP, ~4 ms) is refreshed at most
``derail_rate_hz``. When the run's ``/ltd/summary`` has come and every sample it
announces has been taken (or ``count_wait_s`` ran out), the node publishes
``/twin/summary``: the twin at the refined LTD peaks of the summary
(``lcf_front_N``, ``lcf_rear_N``; the streamed peaks if the summary lacks them),
the 20 indexes (SumY in N), DF_N, DF_Ph, DF_EN, P_derail and the inputs outside
the training ranges. Header ``frame_id`` = run id; stamps = simulation time.

Scenarios: DDS keeps the order of one writer's samples on one topic, never across
topics, and in the pipelined campaign graph run k+1's ``/scenario`` can be taken
before run k's ``/ltd/summary`` (docs/campaign.md "Through the ROS node graph";
the rules of rail_ros.assessor.ConcurrentAssessor). So nothing here depends on
the order across topics. The latest ``MAX_SCENARIOS`` valid scenarios are kept
by id (a later one of the same id replaces it; an invalid one whose id can be
read removes that id). A run binds the latest valid scenario when it is adopted
(the next one if none is held then): its middle vehicle and the inputs of its
``/twin/indexes``, which a later ``/scenario`` leaves alone; if an earlier run had
taken that scenario already, the binding is provisional and the next ``/scenario``
replaces it (the run's own, overtaken by its streams; a run of the same scenario
again gets no new one and keeps it). The summary always
uses the scenario whose id the ``/ltd/summary`` names (bound to the run then, also
for the last ``/twin/indexes``); if it has not come, the summary waits for it as
for missing samples (until none came for ``count_wait_s``), then is an ERROR
naming the id.
"""
from __future__ import annotations

import dataclasses
import math
import time
from typing import Any

import numpy as np
import rail_assess.en14363  # noqa: F401  (imported at start: the twin's ratio limits read it on first use)
import yaml
from diagnostic_msgs.msg import DiagnosticArray
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from rail_core.errors import InputError, check_range
from rail_core.scenario import Scenario, buffer_projection_m
from rail_core.units import KN
from rail_twin.features import INPUT_NAMES, N_INPUTS, OUTPUT_NAMES
from rail_twin.model_io import load_model
from rail_twin.twin import Twin

from .. import msgs
from ..convert import header_frame_id
from ..node_main import RunSummaryNode, node_main
from ..params import ParamSpec, at_least, declare, positive
from ..qos import qos_profile, reader_profile
from ..summary import RunSummary, decode, encode
from ..topics import EN_INDEX_NAMES, TOPICS, coupling_names

MAX_REPORTED_RUNS = 5
MAX_SCENARIOS = 16            # recent valid /scenario messages kept by id (the oldest is dropped)
LCF_FRONT, LCF_REAR = INPUT_NAMES.index("lcf_front_kN"), INPUT_NAMES.index("lcf_rear_kN")
SUMY_OUT = [k for k, n in enumerate(OUTPUT_NAMES) if n.startswith("SumY_")]
# the twin's output order is the ROS index order (YQ_*, dQQ_*, SumY_*): one check at import
assert tuple(OUTPUT_NAMES) == tuple(EN_INDEX_NAMES)


def scenario_inputs(sc: Scenario) -> np.ndarray:
    """(16,) twin inputs of a scenario (rail_twin.features.INPUT_NAMES, their units), the two LCFs 0."""
    values: dict[str, float] = {"curve_radius_m": sc.track.curve_radius_m,
                                "target_speed_kmh": sc.operation.target_speed_kmh,
                                "lcf_front_kN": 0.0, "lcf_rear_kN": 0.0}
    for v, w in zip((20, 21, 22), sc.trio):     # the twin names the trio v20, v21, v22 wherever it sits
        values.update({f"tare_t_v{v}": w.tare_t, f"payload_t_v{v}": w.payload_t,
                       f"length_over_buffers_m_v{v}": w.length_over_buffers_m,
                       f"bogie_spacing_m_v{v}": w.bogie_spacing_m})
    return Twin.input_vector(values)


def declared_id(text: str) -> str | None:
    """The ``id`` an (invalid) /scenario message declares, None if it cannot be read."""
    try:
        d = yaml.safe_load(text)
    except yaml.YAMLError:
        return None
    sid = d.get("id") if isinstance(d, dict) else None
    return str(sid) if isinstance(sid, (str, int)) else None


@dataclasses.dataclass(frozen=True)
class ScenarioInputs:
    """A valid /scenario and what the twin takes from it: the 14 inputs, the middle vehicle's couplings."""

    scenario: Scenario
    x: np.ndarray             # (16,) twin inputs, the two LCFs 0 (scenario_inputs)
    front: int                # 0-based index of coupling m-1 in the stream (m: middle vehicle)
    rear: int                 # 0-based index of coupling m

    @classmethod
    def of(cls, sc: Scenario) -> "ScenarioInputs":
        m = sc.train.middle_vehicle
        return cls(sc, scenario_inputs(sc), m - 2, m - 1)


def index_values(indexes: np.ndarray) -> dict[str, float]:
    """The 20 twin outputs under their ROS names, SI (SumY kN -> N)."""
    out = {n: float(v) for n, v in zip(EN_INDEX_NAMES, indexes)}
    for k in SUMY_OUT:
        out[EN_INDEX_NAMES[k]] = float(indexes[k]) * KN
    return out


class _Run:
    """What the node holds of the followed run: peaks, counts, the summary waited on."""

    def __init__(self, run_id: str) -> None:
        self.run_id = run_id
        self.inputs: ScenarioInputs | None = None      # bound at adoption; the named scenario at the summary
        self.provisional = False                      # bound to a scenario an earlier run had taken already
        self.x = np.zeros(N_INPUTS)                   # the run's own input vector (LCFs set before each use)
        self.min_force_N: np.ndarray | None = None   # running minimum of each coupling force (<= 0), N
        self.n_samples = 0
        self.n_bad = 0
        self.last_stamp_ns = 0
        self.changed = False                          # peaks changed since the last /twin/indexes
        self.published_lcf = (-1.0, -1.0)
        self.derail_lcf = (-1.0, -1.0)                # LCFs the last P(derail) was computed for
        self.p_derail = math.nan
        self.last_derail_s = -math.inf
        self.n_indexes = 0
        self.ltd: RunSummary | None = None
        self.ltd_arrived_s = 0.0
        self.last_sample_s = 0.0                      # monotonic time of the latest coupling sample

    def bind(self, inputs: ScenarioInputs | None) -> None:
        """Take the scenario inputs (a copy of the vector: the stream writes its LCFs in place)."""
        self.inputs = inputs
        if inputs is not None:
            self.x = inputs.x.copy()


class TwinNode(RunSummaryNode):
    """Follows one run: running LCF peaks -> /twin/indexes at a bounded rate -> /twin/summary."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("twin_node", **kwargs)
        self.params = declare(self, [
            ParamSpec("model", "", "twin model directory (rail-safety twin train); empty: the shipped model"),
            ParamSpec("run_id", "", "follow this run (header frame_id); empty: the first seen, then the next"),
            ParamSpec("publish_rate_hz", 50.0, "bound of the /twin/indexes rate, wall clock (Hz)",
                      lambda v: check_range("publish_rate_hz", v, 0.0, 1000.0, lo_open=True)),
            ParamSpec("derail_rate_hz", 5.0, "bound of the P(derail) refresh rate (Hz); 0: only in the summary",
                      at_least("derail_rate_hz", 0.0, "Hz")),
            ParamSpec("count_wait_s", 10.0, "after /ltd/summary, wait for the samples it announces until none "
                      "came for this long (s)",
                      positive("count_wait_s", "s")),
            ParamSpec("exit_after_run", False, "shut the node down after one /twin/summary"),
        ])
        self.twin = self._load(str(self.params["model"]))
        self._names = ("DF_N", "DF_Ph", "DF_EN", *(("P_derail",) if self.twin.has_gp else ()), *EN_INDEX_NAMES,
                       "lcf_front_N", "lcf_rear_N", "n_out_of_range")
        # warm up at start (numba kernels, GP factors, the vehicle catalogue, lazy imports): no callback pays
        buffer_projection_m()
        mid = 0.5 * (self.twin.train_min + self.twin.train_max)
        self.twin.predict_one(mid)
        if self.twin.has_gp:
            self.twin.predict_distribution(mid[None, :])
        self.scenario: Scenario | None = None           # the latest valid /scenario (None after an invalid one)
        self.scenarios: dict[str, ScenarioInputs] = {}  # recent valid ones by id, oldest first
        self._fresh = False                             # the latest valid scenario has not been taken by a run
        self.run: _Run | None = None
        self.done_runs: set[str] = set()
        self.ignored: dict[str, int] = {}
        self.summaries: list[RunSummary] = []
        self._pub = self.create_publisher(JointState, TOPICS["/twin/indexes"].relative,
                                          qos_profile("/twin/indexes"))
        self._pub_summary = self.create_publisher(DiagnosticArray, TOPICS["/twin/summary"].relative,
                                                  qos_profile("/twin/summary"))
        for topic, cls, cb in (("/scenario", String, self._on_scenario), ("/ltd/couplings", JointState,
                               self._on_couplings), ("/ltd/summary", DiagnosticArray, self._on_ltd_summary)):
            # latched inputs keep READER_DEPTH: two runs' summaries arriving before a spin must not overwrite unread
            self.create_subscription(cls, TOPICS[topic].relative, cb, reader_profile(topic))
        self._timer = self.create_timer(1.0 / float(self.params["publish_rate_hz"]), self._on_timer)
        gp = "with" if self.twin.has_gp else "without"
        self.get_logger().info(f"twin model {self.params['model'] or '(shipped)'} loaded ({gp} GP), "
                               f"{self.twin.X_train.shape[0]} training samples")

    @staticmethod
    def _load(path: str) -> Twin:
        try:
            return load_model(path or None)
        except InputError as exc:
            if path or exc.field != "--model":       # a model given, or the shipped one there but unreadable
                raise
            raise InputError("model", "", "a twin model directory (-p model:=DIR): no shipped model is available "
                             "yet; train one with 'rail-safety twin train DATASET --out DIR'") from exc

    # -- GraphNode
    def stop(self, executor: Any) -> None:
        """Wait until the subscribers hold what was published; with exit_after_run exit 1 after an ERROR summary."""
        self.end_of_runs(self._pub, self._pub_summary)

    # -- inputs
    def _on_scenario(self, msg: String) -> None:
        try:
            inputs = ScenarioInputs.of(Scenario.from_yaml(msg.data, where="/scenario"))
        except InputError as exc:
            self.scenario = None
            sid = declared_id(msg.data)
            if sid is not None:                         # the latest of this id is invalid: no older one stands in
                self.scenarios.pop(sid, None)
            self.get_logger().error(f"/scenario: {exc}")
            return
        sc, m = inputs.scenario, inputs.scenario.train.middle_vehicle
        self._keep(inputs)
        self.get_logger().info(f"scenario {sc.id!r}: LCF of couplings {m - 1} and {m} (vehicle {m})")
        run = self.run
        if run is not None and (run.inputs is None or run.provisional):
            run.bind(inputs)                            # a run adopted before its own /scenario came takes it
            run.provisional, self._fresh = False, False
        if run is not None and run.ltd is not None and run.ltd.scenario_id == sc.id:
            self._try_finish()                          # its summary waited for this scenario

    def _keep(self, inputs: ScenarioInputs) -> None:
        """The latest valid scenario, also kept by id (the newest of an id replaces it; at most MAX_SCENARIOS)."""
        self.scenario = inputs.scenario
        self._fresh = True                              # no run has taken it yet
        self.scenarios.pop(inputs.scenario.id, None)
        self.scenarios[inputs.scenario.id] = inputs
        while len(self.scenarios) > MAX_SCENARIOS:
            del self.scenarios[next(iter(self.scenarios))]

    def _follow(self, run_id: str) -> _Run | None:
        """The state of run ``run_id`` if the node follows it (adopting it when free), else None."""
        if self.run is not None and run_id == self.run.run_id:
            return self.run
        wanted = str(self.params["run_id"])
        if self.run is None and run_id not in self.done_runs and (not wanted or run_id == wanted):
            self.run = _Run(run_id)
            self.run.bind(self.scenarios.get(self.scenario.id) if self.scenario is not None else None)
            # the latest scenario, if no earlier run took it; else provisionally (its own /scenario may still come:
            # DDS keeps no order across topics; a run of the same scenario again gets no new one)
            self.run.provisional = not self._fresh and self.run.inputs is not None
            self._fresh = False
            return self.run
        n = self.ignored.get(run_id, 0)
        self.ignored[run_id] = n + 1
        if n == 0 and len(self.ignored) <= MAX_REPORTED_RUNS:
            following = self.run.run_id if self.run is not None else (wanted or "(none: done)")
            self.get_logger().warning(f"ignoring run {run_id!r}: following run {following!r}")
        return None

    def _on_couplings(self, msg: JointState) -> None:
        """O(couplings) per sample, no prediction: the running minimum of the forces."""
        run = self._follow(msg.header.frame_id)
        if run is None:
            return
        f = np.frombuffer(msg.effort, dtype=np.float64) if len(msg.effort) else np.empty(0)
        if run.min_force_N is None:
            if f.size == 0 or list(msg.name) != coupling_names(f.size) or (
                    run.inputs is not None and f.size != run.inputs.scenario.train.n_wagons):
                return self._bad(run, msg, f.size)
            run.min_force_N = np.zeros(f.size)        # LCF = -min(0, force): starts at 0
        elif f.size != run.min_force_N.size:
            return self._bad(run, msg, f.size)
        np.minimum(run.min_force_N, f, out=run.min_force_N)
        run.n_samples += 1
        run.last_sample_s = time.monotonic()
        run.last_stamp_ns = int(msg.header.stamp.sec) * 1_000_000_000 + int(msg.header.stamp.nanosec)
        run.changed = True
        if run.ltd is not None:
            self._try_finish()

    def _bad(self, run: _Run, msg: JointState, n: int) -> None:
        run.n_bad += 1
        if run.n_bad == 1:
            want = run.inputs.scenario.train.n_wagons if run.inputs is not None else "the scenario's"
            self.get_logger().error(f"/ltd/couplings of run {run.run_id!r}: {n} forces named {list(msg.name)[:3]}..., "
                                    f"expected {want} couplings c01..cNN; sample ignored")

    def _on_ltd_summary(self, msg: DiagnosticArray) -> None:
        try:
            s = decode("/ltd/summary", msg)
        except InputError as exc:
            self.get_logger().error(f"/ltd/summary: {exc}")
            return
        run = self._follow(s.run_id or (header_frame_id(msg) or ""))
        if run is None:
            return
        run.ltd, run.ltd_arrived_s = s, time.monotonic()
        self._try_finish()

    # -- outputs
    def _lcf_N(self, run: _Run) -> tuple[float, float]:
        """Streamed peak LCF (N) at the front and rear of the middle vehicle."""
        sc = run.inputs
        if run.min_force_N is None or sc is None or sc.front < 0 or sc.rear >= run.min_force_N.size:
            return 0.0, 0.0
        return -float(run.min_force_N[sc.front]), -float(run.min_force_N[sc.rear])

    def _on_timer(self) -> None:
        run = self.run
        if run is None:
            return
        if run.ltd is not None:
            self._try_finish()
            return
        if run.inputs is None or run.min_force_N is None:
            return
        if run.changed:
            self._publish_indexes(run)
        elif self.twin.has_gp and run.derail_lcf != run.published_lcf:
            self._publish_indexes(run, refresh=True)     # P(derail) lagged the peaks: catch up when allowed

    def _publish_indexes(self, run: _Run, refresh: bool = False) -> None:
        """Predict at the streamed peaks and publish, if they changed (or ``refresh`` and P(derail) is due)."""
        lcf = self._lcf_N(run)
        run.changed = False
        now = time.monotonic()
        rate = float(self.params["derail_rate_hz"])
        p_due = self.twin.has_gp and rate > 0 and lcf != run.derail_lcf and now - run.last_derail_s >= 1.0 / rate
        if lcf == run.published_lcf and not (refresh and p_due):
            return
        if self._pub.get_subscription_count() == 0:
            # nobody matched yet (a graph starting on a slow machine: the recorder may match after the first
            # run's samples): not published, not counted, so the summary's count is what a subscriber could get
            run.published_lcf = lcf
            return
        x = run.x
        x[LCF_FRONT], x[LCF_REAR] = lcf[0] / KN, lcf[1] / KN
        try:
            one = self.twin.predict_one(x)
        except InputError as exc:                      # a non-finite force in the stream
            self.get_logger().error(f"run {run.run_id!r}: {exc}; no prediction")
            run.published_lcf = lcf
            return
        if p_due:
            run.p_derail = float(self.twin.predict_distribution(x[None, :]).derail.p[0])
            run.derail_lcf, run.last_derail_s = lcf, now
        vals = [one.df_n, one.df_ph, one.df_en, *((run.p_derail,) if self.twin.has_gp else ()),
                *index_values(one.indexes).values(), lcf[0], lcf[1], float(one.n_out_of_range)]
        self._pub.publish(msgs.joint_state(self._names, np.array(vals), np.empty(0), np.empty(0),
                                           run.last_stamp_ns, run.run_id))
        run.published_lcf = lcf
        run.n_indexes += 1

    def _try_finish(self) -> None:
        run = self.run
        assert run is not None and run.ltd is not None
        want = int(run.ltd.counts.get("/ltd/couplings", 0))
        complete = run.n_samples + run.n_bad >= want
        named = self.scenarios.get(run.ltd.scenario_id)
        idle = time.monotonic() - max(run.ltd_arrived_s, run.last_sample_s)   # samples still coming: wait on
        if not (complete and (named is not None or not run.ltd.ok)) and idle < float(self.params["count_wait_s"]):
            return                                      # (a failed LTD run needs no scenario)
        if named is not None:
            run.bind(named)                             # the summary's scenario, whatever came since adoption
        if run.changed and run.inputs is not None and run.min_force_N is not None:
            self._publish_indexes(run)                  # the stream ends at the final streamed peaks
        s = self._summary(run, want, complete)
        self._pub_summary.publish(msgs.diagnostic_array([encode(s, self.get_name())], s.stamp_ns, s.run_id))
        self.summaries.append(s)
        if s.ok:          # two call sites: rclpy forbids one call site logging at two severities
            self.get_logger().info(f"run {run.run_id!r}: {s.message}")
        else:
            self.get_logger().error(f"run {run.run_id!r}: {s.message}")
        self.done_runs.add(run.run_id)
        self.run = None

    def _summary(self, run: _Run, want: int, complete: bool) -> RunSummary:
        ltd = run.ltd
        assert ltd is not None
        counts = {"/twin/indexes": run.n_indexes}
        labels = {"stream_complete": "true" if complete else "false"}
        inputs = self.scenarios.get(ltd.scenario_id)     # the scenario the summary names (bound to the run)
        streamed = self._lcf_N(run)
        base = {"n_coupling_samples": float(run.n_samples)}
        if run.inputs is not None:                       # the middle vehicle's couplings are known
            base.update(streamed_lcf_front_N=streamed[0], streamed_lcf_rear_N=streamed[1])

        def failed(why: str) -> RunSummary:
            return RunSummary("/twin/summary", run.run_id, ltd.scenario_id, False, why, counts, base,
                              {**labels, "status": "failed"}, ltd.stamp_ns)

        if not ltd.ok:
            return failed(f"the LTD run failed ({ltd.message[:200]}): no twin prediction")
        if inputs is None:
            return failed(f"no valid /scenario with id {ltd.scenario_id!r} (none came for "
                          f"{self.params['count_wait_s']:g} s after the LTD summary): no twin prediction")
        front, rear = ltd.values.get("lcf_front_N"), ltd.values.get("lcf_rear_N")
        if front is not None and rear is not None and math.isfinite(front) and math.isfinite(rear):
            lcf, labels["lcf_source"] = (float(front), float(rear)), "/ltd/summary"
        else:
            lcf, labels["lcf_source"] = streamed, "/ltd/couplings"
        x = inputs.x.copy()
        x[LCF_FRONT], x[LCF_REAR] = lcf[0] / KN, lcf[1] / KN
        try:
            one = self.twin.predict_one(x)
        except InputError as exc:
            return failed(f"twin input: {exc}")
        values = {**base, "DF_N": one.df_n, "DF_Ph": one.df_ph, "DF_EN": one.df_en, **index_values(one.indexes),
                  "lcf_front_N": lcf[0], "lcf_rear_N": lcf[1], "n_out_of_range": float(one.n_out_of_range)}
        ptext = ""
        if self.twin.has_gp:
            d = self.twin.predict_distribution(x[None, :])
            values.update(P_derail=float(d.derail.p[0]), DF_EN_mean=float(d.derail.ratio_mean[0]),
                          DF_EN_std=float(d.derail.ratio_std[0]))
            ptext = f", P(DF_EN > 1) = {values['P_derail']:.3f}"
        flagged = [INPUT_NAMES[k] for k in np.flatnonzero(self.twin.out_of_range(x[None, :])[0])]
        labels["out_of_range"] = ",".join(flagged)
        msg = (f"twin DF_EN = {one.df_en:.3f} (DF_N {one.df_n:.3f}, DF_Ph {one.df_ph:.3f}){ptext} at LCF front "
               f"{lcf[0] / KN:.1f} kN, rear {lcf[1] / KN:.1f} kN ({labels['lcf_source']})")
        if flagged:
            msg += f"; extrapolating in {', '.join(flagged)}"
        if not complete:
            msg += f"; /ltd/couplings {run.n_samples} of {want} samples: none came for {self.params['count_wait_s']:g} s"
        return RunSummary("/twin/summary", run.run_id, ltd.scenario_id, True, msg, counts, values, labels,
                          ltd.stamp_ns)


def main(args: list[str] | None = None) -> None:
    """``ros2 run rail_safety twin_node``; a missing or invalid model: one line, exit 2."""
    node_main(TwinNode, "twin_node", args)


if __name__ == "__main__":
    main()
