"""The rule wiring of the assess node: messages in, statuses out, no ROS (live and offline alike).

:class:`GraphAssessor` follows one run (its id is the header ``frame_id`` of
every stamped message, docs/ros.md "Runs"): the run it is given, else the
first it sees, and after that run's verdict the next one. Messages of other
runs are ignored and reported once (WARN ``input run``). With ``follow="each"``
(a campaign through one graph, docs/campaign.md "Through the ROS node graph")
every ``/scenario`` message starts a new run: what still waits of the previous
run is judged at once (missing samples reported), the per-run state is reset,
the next stamped message names the run, and messages of runs already ended are
ignored, so consecutive runs never mix. :class:`ConcurrentAssessor` (``follow="all"``, the
pipelined campaign graph) holds several runs at once, one :class:`GraphAssessor` per run id,
so that run k's MB summary is still judged after run k+1 has started.

Verdicts wait for their data: a summary announces how many samples its stage
streamed (``count:TOPIC``); the verdict is given when the assessor holds that
many of each, or, ``count_wait_s`` after the summary arrived (:meth:`poll`, or
at the end of a bag: :meth:`finish`), as an ERROR ``run TOPIC`` status naming
the missing counts beside the rule verdict. Streamed peaks are running maxima
over every sample of the run, so they are complete when the verdict is given.

Rules: ``/ltd/summary`` -> UIC IRS 40421 on the middle wagon
(:func:`rail_assess.irs40421.assess_middle_wagon`, Paper eq. 4, docs/assess.md);
``/mb/summary`` and ``/twin/summary`` -> EN 14363 (:func:`rail_assess.en14363.assess_en`,
Paper eqs. 5-7) from ``YQ_w1R..YQ_w4L`` and ``SumY_ws1..SumY_ws4`` (N), or from
``DF_N`` and ``DF_Ph`` when the indexes are not given. Bad input gives one ERROR
``input TOPIC`` status (field, value, allowed) and leaves the state as it was.
"""
from __future__ import annotations

import dataclasses
import time
from typing import Any, Callable

import numpy as np

from rail_assess.en14363 import assess_en, axle_load_N
from rail_assess.irs40421 import assess_middle_wagon
from rail_assess.verdict import Level, verdict_level
from rail_core.errors import InputError
from rail_core.scenario import Scenario

from .convert import Status, check_joint_state, header_frame_id, header_stamp_ns
from .summary import RunSummary, decode, ltd_run_ok
from .topics import EN_RATIO_NAMES, WHEELS, WHEELSETS, coupling_names, vehicle_names

JOINT_PREFIX = {"/ltd/couplings": "c", "/ltd/vehicles": "v"}
MAX_REPORTED_RUNS = 5          # foreign runs reported by a WARN each; further ones are only counted
FOLLOW_MODES = ("next", "each", "all")   # next: run_id, else the first seen, then the next; each: every /scenario
#                                          starts one; all: every run at once (runs overlap: a pipelined campaign)
MAX_OPEN_RUNS = 16             # follow = 'all': runs held at once (the oldest is closed, what waits judged)


@dataclasses.dataclass
class RunState:
    """What the assessor holds of one run: samples received per stream, running peak compression."""

    received: dict[str, int] = dataclasses.field(default_factory=dict)
    last_s: float = -float("inf")                    # assessor clock at the latest sample counted
    peak_compression_N: np.ndarray | None = None     # per coupling, max(0, -force) over the stream

    def count(self, topic: str) -> None:
        self.received[topic] = self.received.get(topic, 0) + 1


@dataclasses.dataclass
class _Pending:
    summary: RunSummary
    arrived_s: float


@dataclasses.dataclass
class GraphAssessor:
    """Messages in (:meth:`on_scenario`, :meth:`on_joint_state`, :meth:`on_clock`, :meth:`on_summary`),
    statuses to publish out; :meth:`poll` and :meth:`finish` give the verdicts whose wait ran out."""

    node_name: str = "assess_node"
    run_id: str | None = None             # follow this run; None: the first seen (then the next after a verdict)
    count_wait_s: float = 10.0
    clock: Callable[[], float] = time.monotonic
    scenario: Scenario | None = None
    verdicts: dict[str, Status] = dataclasses.field(default_factory=dict)
    input_errors: int = 0
    last_stamp_ns: int = 0
    pinned: bool = False
    runs: dict[str, RunState] = dataclasses.field(default_factory=dict)
    pending: dict[str, _Pending] = dataclasses.field(default_factory=dict)      # topic -> summary waiting
    assessed: dict[str, RunSummary] = dataclasses.field(default_factory=dict)   # topic -> summary judged
    ignored: dict[str, int] = dataclasses.field(default_factory=dict)           # foreign run id -> messages
    follow: str = "next"
    ended: set[str] = dataclasses.field(default_factory=set)                  # runs closed by a new /scenario
    _names: dict[tuple[str, int], list[str]] = dataclasses.field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.follow not in FOLLOW_MODES or self.follow == "all":
            raise InputError("follow", self.follow, f"one of {FOLLOW_MODES[:2]} (for 'all': make_assessor, "
                             "ConcurrentAssessor)")
        if self.follow == "each" and self.run_id is not None:
            raise InputError("run_id", self.run_id, "empty with follow = 'each' (each /scenario starts a run)")
        self.pinned = self.run_id is not None

    # ------------------------------------------------------------------ runs
    @property
    def state(self) -> RunState:
        return self.runs.setdefault(self.run_id or "", RunState())

    def _follow(self, run_id: str | None) -> tuple[bool, list[Status]]:
        """Whether a message of ``run_id`` belongs to the followed run; reports a foreign run once."""
        if run_id is None or run_id == self.run_id:
            return True, []
        if run_id in self.ended:                 # a late message of a run already closed: never reopen it
            self.ignored[run_id] = self.ignored.get(run_id, 0) + 1
            return False, []
        if self.run_id is None:                  # samples counted before the first run id belong to it
            self.runs[run_id] = self.runs.pop("", RunState())
            self.run_id = run_id
            return True, []
        if not self.pinned and not self.pending and self._verdict_done():
            self.run_id = run_id
            self.verdicts, self.assessed = {}, {}
            return True, []
        first = run_id not in self.ignored
        self.ignored[run_id] = self.ignored.get(run_id, 0) + 1
        if not first or len(self.ignored) > MAX_REPORTED_RUNS:
            return False, []
        msg = f"ignoring run {run_id!r}: following run {self.run_id!r}"
        return False, [Status(Level.WARN, f"{self.node_name}: input run", msg, self.run_id or "",
                              (("run_id", self.run_id), ("ignored_run_id", run_id)), self.last_stamp_ns)]

    def _count(self, st: RunState, topic: str) -> None:
        st.count(topic)
        st.last_s = self.clock()

    def _verdict_done(self) -> bool:
        return bool(self.assessed)

    # ------------------------------------------------------------------ inputs
    def on_scenario(self, text: str) -> list[Status]:
        try:
            sc = Scenario.from_yaml(text, where="/scenario")
        except InputError as exc:
            return [self._error("/scenario", exc)]
        except Exception as exc:          # YAML that is not a mapping etc.
            return [self._error("/scenario", InputError("/scenario.data", text[:80], f"scenario YAML ({exc})"))]
        out = self._next_run() if self.follow == "each" else []
        self.scenario = sc
        return out + self._try_all()

    def _next_run(self) -> list[Status]:
        """follow = 'each': close the current run (judge what waits now) and expect a new one."""
        out = self._try_all(lambda p: True) if self.pending else []
        self.pending = {}                 # summaries of no valid scenario: dropped with their run
        if self.run_id is not None:
            self.ended.add(self.run_id)
        self.run_id = None
        self.runs, self.verdicts, self.assessed = {}, {}, {}
        return out

    def on_clock(self, msg: Any = None) -> list[Status]:
        """A /clock sample (no header: it counts for the followed run)."""
        self._count(self.state, "/clock")
        return self._try_all() if self.pending else []

    def on_stream(self, topic: str, msg: Any) -> list[Status]:
        """A stamped stream sample that is only counted (e.g. /mb/wheel_forces)."""
        ok, out = self._follow(header_frame_id(msg))
        if ok:
            self._seen(msg)
            self._count(self.state, topic)
            if self.pending:
                out += self._try_all()
        return out

    def on_joint_state(self, topic: str, msg: Any) -> list[Status]:
        """/ltd/couplings or /ltd/vehicles: checked, counted; couplings update the peak compression."""
        prefix = JOINT_PREFIX.get(topic)
        if prefix is None:
            return self.on_stream(topic, msg)
        ok, out = self._follow(header_frame_id(msg))
        if not ok:
            return out
        stamp = self._seen(msg)
        n = len(msg.name)
        key = (prefix, n)
        names = self._names.get(key)
        if names is None:
            names = self._names[key] = coupling_names(n) if prefix == "c" else vehicle_names(n)
        expected = self._expected_n(prefix)
        try:
            if expected is not None and n != expected:
                raise InputError(f"{topic}.name", f"{n} names", f"the {expected} names of the scenario's train")
            arrays = check_joint_state(msg, topic, names)
        except InputError as exc:
            return out + [self._error(topic, exc, stamp)]
        st = self.state
        self._count(st, topic)
        if prefix == "c":
            comp = np.maximum(0.0, -arrays["effort"])
            st.peak_compression_N = comp if st.peak_compression_N is None or st.peak_compression_N.size != n \
                else np.maximum(st.peak_compression_N, comp)
        if self.pending:
            out += self._try_all()
        return out

    def on_summary(self, topic: str, msg: Any) -> list[Status]:
        stamp = self._seen(msg)
        try:
            s = decode(topic, msg)
        except InputError as exc:
            return [self._error(topic, exc, stamp)]
        ok, out = self._follow(s.run_id or None)
        if not ok:
            return out
        self.pending[topic] = _Pending(s, self.clock())
        self.assessed.pop(topic, None)
        return out + self._try_all()

    def poll(self) -> list[Status]:
        """Verdicts of summaries whose wait for their samples ran out (call periodically)."""
        now = self.clock()
        # given up when nothing came for count_wait_s since the summary (samples still coming: wait on)
        last = self.state.last_s
        return self._try_all(lambda p: now - max(p.arrived_s, last) >= self.count_wait_s)

    def finish(self) -> list[Status]:
        """End of input (bag read to its end): every waiting summary is judged now."""
        return self._try_all(lambda p: True)

    def unassessed(self) -> list[Status]:
        """ERROR statuses for summaries still waiting (no scenario with their id came)."""
        want = self.scenario.id if self.scenario is not None else None
        return [self._error(t, InputError("/scenario", want, f"a valid scenario with id {p.summary.scenario_id!r} "
                                                             f"(the {t} scenario_id)"), p.summary.stamp_ns)
                for t, p in self.pending.items()]

    # ------------------------------------------------------------------ waiting
    def missing(self, s: RunSummary) -> dict[str, tuple[int, int]]:
        """topic -> (received, announced) for the streams of ``s`` not yet complete."""
        rec = self.state.received
        return {t: (rec.get(t, 0), n) for t, n in s.counts.items() if rec.get(t, 0) < n}

    def _try_all(self, give_up: Callable[[_Pending], bool] | None = None) -> list[Status]:
        out: list[Status] = []
        for topic in list(self.pending):
            p = self.pending[topic]
            if self.scenario is None or self.scenario.id != p.summary.scenario_id:
                continue                                  # kept: judged when its scenario arrives
            missing = self.missing(p.summary)
            if missing and not (give_up and give_up(p)):
                continue
            del self.pending[topic]
            out += self._assess(topic, p.summary, missing)
        return out

    # ------------------------------------------------------------------ verdicts
    def _assess(self, topic: str, s: RunSummary, missing: dict[str, tuple[int, int]]) -> list[Status]:
        assert self.scenario is not None
        for name in [k for k, v in self.verdicts.items() if v.values and dict(v.values).get("topic") == topic]:
            del self.verdicts[name]                       # a new summary of a topic replaces its verdicts
        out: list[Status] = []
        failed = not s.ok or (topic == "/ltd/summary" and not ltd_run_ok(s.labels))
        if failed:
            out.append(self._run_status(topic, s, f"the run failed ({s.message[:200]}): no rule verdict",
                                        (("value", s.labels.get("status", "failed")),
                                         ("allowed", "a converged run ending at standstill"))))
        else:
            try:
                out += self._irs(s) if topic == "/ltd/summary" else self._en(topic, s)
            except InputError as exc:
                return [self._error(topic, exc, s.stamp_ns)]
        if missing:
            text = ", ".join(f"{t} {r} of {n}" for t, (r, n) in missing.items())
            out.append(self._run_status(topic, s, f"samples missing after {self.count_wait_s:g} s: {text}",
                                        tuple((f"received:{t}", r) for t, (r, _) in missing.items())
                                        + tuple((f"count:{t}", n) for t, (_, n) in missing.items())))
        out = [dataclasses.replace(x, stamp_ns=s.stamp_ns) for x in out]
        for x in out:
            self.verdicts[x.name] = x
        self.assessed[topic] = s
        return out

    def _run_status(self, topic: str, s: RunSummary, text: str, extra: tuple) -> Status:
        return Status(Level.ERROR, f"{self.node_name}: run {topic}", f"{topic}: {text}", s.scenario_id,
                      (("run_id", s.run_id), ("scenario_id", s.scenario_id), ("topic", topic)) + extra)

    def _irs(self, s: RunSummary) -> list[Status]:
        sc = self.scenario
        assert sc is not None
        n_c = sc.train.n_vehicles - 1
        got = int(s.values.get("n_couplings", n_c))
        if got != n_c:
            raise InputError("/ltd/summary.n_couplings", got, f"{n_c} (the scenario's train)")
        v = assess_middle_wagon(sc, s.number("lcf_front_N"), s.number("lcf_rear_N"))
        m = sc.train.middle_vehicle
        kv: list[tuple[str, Any]] = [("run_id", s.run_id), ("scenario_id", sc.id), ("topic", "/ltd/summary"),
                                     ("DF_IRS", v.df_irs), ("derailed", v.derailed), ("governing", v.governing)]
        peaks = self.state.peak_compression_N if s.run_id == self.run_id else None
        for k, name in ((m - 1, f"c{m - 1:02d}"), (m, f"c{m:02d}")):
            kv += [(f"{name}.LCF_N", v.lcf_N[name]), (f"{name}.PLCF_N", v.plcf_N[name]),
                   (f"{name}.ratio", v.ratios[name])]
            if peaks is not None and peaks.size == n_c:
                kv.append((f"{name}.streamed_LCF_N", float(peaks[k - 1])))
        kv += [(f"count:{t}", n) for t, n in s.counts.items()]
        label = "derailed" if v.derailed else "not derailed"
        msg = f"DF_IRS = {v.df_irs:.3f} ({label}; governing {v.governing})"
        return [Status(v.level, f"{self.node_name}: IRS 40421 DF_IRS", msg, sc.id, tuple(kv))]

    def _en(self, topic: str, s: RunSummary) -> list[Status]:
        """EN 14363 from Y/Q per wheel and SumY per wheelset (or from DF_N and DF_Ph) of an MB/twin summary."""
        sc = self.scenario
        assert sc is not None
        src = topic.strip("/").split("/")[0]
        keys_yq, keys_sumy = [f"YQ_{w}" for w in WHEELS], [f"SumY_{w}" for w in WHEELSETS]
        extra: list[tuple[str, Any]] = []
        if all(k in s.values for k in keys_yq + keys_sumy):
            yq = {w: s.number(f"YQ_{w}") for w in WHEELS}
            sumy = {w: s.number(f"SumY_{w}") for w in WHEELSETS}
            ev = assess_en(yq, sumy, axle_load_N(sc.trio[1].mass_t))
            dfs = {"DF_N": ev.df_n, "DF_Ph": ev.df_ph, "DF_EN": ev.df_en}
            extra = [("governing_wheel", ev.governing_wheel), ("governing_wheelset", ev.governing_wheelset)]
        elif "DF_N" in s.values and "DF_Ph" in s.values:
            dfn, dfp = s.number("DF_N"), s.number("DF_Ph")
            dfs = {"DF_N": dfn, "DF_Ph": dfp, "DF_EN": max(dfn, dfp)}
        else:
            raise InputError(f"{topic}.values", sorted(s.values)[:6],
                             "YQ_w1R..YQ_w4L and SumY_ws1..SumY_ws4, or DF_N and DF_Ph")
        for key in ("DF_N", "DF_Ph"):
            if dfs[key] < 0:
                raise InputError(f"{topic}.{key}", dfs[key], "a risk ratio >= 0")
        if "P_derail" in s.values:
            extra.append(("P_derail", s.values["P_derail"]))
        out = []
        for key in EN_RATIO_NAMES:
            df = dfs[key]
            kv = (("run_id", s.run_id), ("scenario_id", sc.id), ("topic", topic), (key, df), ("source", src),
                  *extra)
            out.append(Status(verdict_level(df), f"{self.node_name}: EN 14363 {key} ({src})", f"{key} = {df:.3f}",
                              sc.id, kv))
        return out

    # ------------------------------------------------------------------ helpers
    def _expected_n(self, prefix: str) -> int | None:
        if self.scenario is None:
            return None
        nv = self.scenario.train.n_vehicles
        return nv - 1 if prefix == "c" else nv

    def _seen(self, msg: Any) -> int | None:
        stamp = header_stamp_ns(msg)
        if stamp is not None and stamp > self.last_stamp_ns:
            self.last_stamp_ns = stamp
        return stamp

    def _error(self, topic: str, exc: InputError, stamp_ns: int | None = None) -> Status:
        self.input_errors += 1
        hw = self.scenario.id if self.scenario is not None else ""
        run = (("run_id", self.run_id),) if self.run_id is not None else ()      # the run it came in, if named
        return Status(Level.ERROR, f"{self.node_name}: input {topic}", str(exc), hw,
                      (("topic", topic), ("field", str(exc.field)), ("value", str(exc.value)[:200]),
                       ("allowed", str(exc.allowed)), *run), self.last_stamp_ns if stamp_ns is None else stamp_ns)

    def verdict(self) -> dict[str, Any]:
        """JSON-ready verdict: worst level over the rules, every rule status, the counts it rests on."""
        worst = max((s.level for s in self.verdicts.values()), default=None)
        stamps = [s.stamp_ns for s in self.verdicts.values() if s.stamp_ns is not None]
        counts = {t: {"announced": n, "received": self.state.received.get(t, 0)}
                  for s in self.assessed.values() for t, n in s.counts.items()}
        return {"run_id": self.run_id, "scenario_id": self.scenario.id if self.scenario else None,
                "level": worst.name if worst is not None else None,
                "stamp_ns": max(stamps) if stamps else None, "counts": counts,
                "rules": {k: s.to_dict() for k, s in self.verdicts.items()}}


@dataclasses.dataclass
class ConcurrentAssessor:
    """``follow = 'all'``: every run at once, for runs that overlap (docs/campaign.md 10, the pipelined campaign).

    One :class:`GraphAssessor` per run id (its own scenario, counts, peaks, waiting summaries and
    verdicts). DDS keeps the order of one writer's samples on one topic, not across topics, so
    nothing here depends on the order in which different topics arrive:

    - **Runs** are named by the header ``frame_id`` of stamped messages (summaries by ``run_id``).
      A ``/scenario`` opens a run whose id is not known yet; the first LTD stream sample with an
      unknown id names it (or a summary naming that scenario: an LTD run that failed before
      streaming); an LTD run named before any ``/scenario`` waited for it (its ``/scenario`` was
      overtaken by its own streams) takes the next ``/scenario`` instead. Anything else of an
      unknown run (a late MB or twin sample, a latched summary) opens a run of its own with the
      scenario its summary names, and never takes the next run's scenario.
    - **Scenarios** are bound by id: a summary is judged with the ``/scenario`` whose id it names
      (the recent ones are kept by id), and waits for it if it has not come; the scenario a run
      took when it opened is only used to check its stream lengths until then.
    - **Header-less ``/clock``** samples come from the one ltd_node, a run at a time, each run's
      simulation time starting again: a stamp not later than the previous one starts the next
      clock segment. A segment belongs to the next run seen on an LTD stream (``/ltd/couplings``,
      ``/ltd/vehicles``) whose first stamp is the segment's first (ltd_node stamps a step's
      clock and stream samples alike), so a run that streamed nothing, or whose ``/clock`` was
      not received from its start (a recorder matched late), takes none and shifts no later run.
      Samples of a segment whose run has not been seen yet are counted for it when it is.

    Runs stay open until more than ``max_open_runs`` are held: the oldest is then closed (what
    waits is judged, with the missing counts), and late messages of a closed run are ignored.
    The interface is the assessor's: :meth:`on_scenario`, :meth:`on_clock`, :meth:`on_stream`,
    :meth:`on_joint_state`, :meth:`on_summary`, :meth:`poll`, :meth:`finish`, :meth:`verdict`.
    """

    node_name: str = "assess_node"
    count_wait_s: float = 10.0
    clock: Callable[[], float] = time.monotonic
    max_open_runs: int = MAX_OPEN_RUNS
    scenario: Scenario | None = None                      # the latest valid /scenario
    scenarios: dict[str, Scenario] = dataclasses.field(default_factory=dict)   # recent valid ones by id
    runs: dict[str, GraphAssessor] = dataclasses.field(default_factory=dict)   # open runs, oldest first
    ended: set[str] = dataclasses.field(default_factory=set)
    ignored: dict[str, int] = dataclasses.field(default_factory=dict)
    last_stamp_ns: int = 0
    _unnamed: GraphAssessor | None = None                 # opened by the latest /scenario, no message named it yet
    _awaiting: list[GraphAssessor] = dataclasses.field(default_factory=list)  # named before their /scenario came
    _ltd_runs: list[str] = dataclasses.field(default_factory=list)   # run ids in the order their LTD streams began
    _ltd_first_ns: dict[str, int | None] = dataclasses.field(default_factory=dict)  # run -> its first LTD stamp
    _next_ltd: int = 0                                    # index in _ltd_runs of the next run a segment may take
    _seg_started: bool = False                            # a /clock segment has begun
    _seg_run: str | None = None                           # the run of the current /clock segment (None: not yet)
    _seg_first_ns: int | None = None                      # stamp of the segment's first sample
    _seg_waiting: int = 0                                 # its samples counted before its run was found
    _last_clock_ns: int | None = None
    _last_judged: GraphAssessor | None = None
    _errors: int = 0

    follow = "all"

    # ------------------------------------------------------------------ runs
    def _new(self, sc: Scenario | None) -> GraphAssessor:
        return GraphAssessor(node_name=self.node_name, count_wait_s=self.count_wait_s, clock=self.clock, scenario=sc)

    def _current(self) -> GraphAssessor | None:
        """The run of the current /clock segment, else the latest LTD run, else the one opened last."""
        if self._seg_run is not None and self._seg_run in self.runs:
            return self.runs[self._seg_run]
        for rid in reversed(self._ltd_runs):
            if rid in self.runs:
                return self.runs[rid]
        return self._unnamed

    @property
    def run_id(self) -> str | None:
        """The run streaming (its /clock segment's, else the latest LTD run's), None before one is named."""
        a = self._current()
        return a.run_id if a is not None else None

    @property
    def input_errors(self) -> int:
        return self._errors + sum(a.input_errors for a in self.runs.values())

    def _route(self, run_id: str | None, topic: str = "", msg: Any = None,
               scenario_id: str | None = None) -> GraphAssessor | None:
        """The assessor of ``run_id``, None if the run ended. A new run's first LTD stream sample (or a summary
        naming the scenario of the run the latest /scenario opened) names that run; an LTD run without one takes
        the next /scenario; anything else of an unknown run (a late MB or twin message, a latched summary) opens
        a run of its own, with the scenario its summary names."""
        if run_id is None:
            return self._current() or self._open_unnamed()
        a = self.runs.get(run_id)
        if a is None:
            if run_id in self.ended:
                self.ignored[run_id] = self.ignored.get(run_id, 0) + 1
                return None
            u = self._unnamed
            if u is not None and (topic in JOINT_PREFIX or (
                    scenario_id is not None and u.scenario is not None and u.scenario.id == scenario_id)):
                a, self._unnamed = u, None
            elif topic in JOINT_PREFIX:             # its /scenario has not come: it takes the next one
                a = self._new(None)
                self._awaiting.append(a)
            else:
                a = self._new(self.scenarios.get(scenario_id) if scenario_id else None)
            a._follow(run_id)                       # adopts the id
            a.pinned = True                         # never switches to another run
            self.runs[run_id] = a
        if topic in JOINT_PREFIX and run_id not in self._ltd_first_ns:
            self._ltd_runs.append(run_id)           # its LTD streams began: it may own the next /clock segment
            self._ltd_first_ns[run_id] = header_stamp_ns(msg) if msg is not None else None
            self._bind_segment()
        return a

    def _bind_segment(self) -> None:
        """Give the current /clock segment its run: the next LTD run whose first stamp is the segment's first
        (ltd_node stamps a step's clock and stream samples alike; runs passed over streamed no clock from their
        start, e.g. a recorder that matched /clock later), then count the samples that waited for it."""
        if not self._seg_started or self._seg_run is not None:
            return
        for j in range(self._next_ltd, len(self._ltd_runs)):
            rid = self._ltd_runs[j]
            first = self._ltd_first_ns[rid]
            if self._seg_first_ns is None or first is None or first == self._seg_first_ns:
                self._seg_run, self._next_ltd = rid, j + 1
                a = self.runs.get(rid)
                for _ in range(self._seg_waiting if a is not None else 0):
                    self._judged(a, a.on_clock(None))
                self._seg_waiting = 0
                return

    def _open_unnamed(self) -> GraphAssessor:
        """A run opened by a /scenario, named by the next stamped message of an unknown run."""
        self._unnamed = self._new(self.scenario)
        return self._unnamed

    def _close_old(self) -> list[Status]:
        out: list[Status] = []
        while len(self.runs) > self.max_open_runs:
            rid, a = next(iter(self.runs.items()))
            out += a.finish()
            del self.runs[rid]
            self.ended.add(rid)
            self._awaiting = [x for x in self._awaiting if x is not a]
        return out

    def _judged(self, a: GraphAssessor, out: list[Status]) -> list[Status]:
        if any(": input " not in s.name for s in out):
            self._last_judged = a
        return out

    def _bind(self, a: GraphAssessor, sc: Scenario) -> None:
        """``a`` takes ``sc`` (the scenario its summary names); it no longer waits for a /scenario."""
        a.scenario = sc
        self._awaiting = [x for x in self._awaiting if x is not a]

    # ------------------------------------------------------------------ inputs
    def on_scenario(self, text: str) -> list[Status]:
        probe = self._new(None)
        out = probe.on_scenario(text)           # parses and checks it (an ERROR input status if bad)
        sc = probe.scenario
        if sc is None:
            self._errors += probe.input_errors
            return out
        self.scenario = sc
        self.scenarios.pop(sc.id, None)
        self.scenarios[sc.id] = sc
        while len(self.scenarios) > 4 * self.max_open_runs:
            del self.scenarios[next(iter(self.scenarios))]
        out = []
        claimed = False
        for a in self.runs.values():            # summaries naming this scenario that came before it
            if any(p.summary.scenario_id == sc.id for p in a.pending.values()) and (
                    a.scenario is None or a.scenario.id != sc.id):
                claimed = claimed or any(x is a for x in self._awaiting)
                self._bind(a, sc)
                out += self._judged(a, a._try_all())
        if not claimed:                         # the oldest run whose streams overtook their /scenario
            waiting = next((x for x in self._awaiting if not x.pending), None)   # (no summary names another)
            if waiting is not None:
                self._bind(waiting, sc)
            else:
                self._open_unnamed()
        return out + self._close_old()

    def on_clock(self, msg: Any = None) -> list[Status]:
        """A /clock sample (``msg`` with its ``clock`` stamp; None: no stamp, the current segment)."""
        stamp = _clock_ns(msg)
        if not self._seg_started or (stamp is not None and self._last_clock_ns is not None
                                     and stamp <= self._last_clock_ns):
            self._seg_started, self._seg_run, self._seg_first_ns = True, None, stamp   # a run's time has started
            self._seg_waiting = 0
            self._bind_segment()
        if stamp is not None:
            self._last_clock_ns = stamp
        if self._seg_run is None:                   # its run's LTD streams have not been seen yet
            self._seg_waiting += 1
            return []
        a = self.runs.get(self._seg_run)
        if a is None:                               # a run already closed
            return []
        return self._judged(a, a.on_clock(msg))

    def on_stream(self, topic: str, msg: Any) -> list[Status]:
        self._seen(msg)
        a = self._route(header_frame_id(msg), topic, msg)
        return [] if a is None else self._judged(a, a.on_stream(topic, msg)) + self._close_old()

    def on_joint_state(self, topic: str, msg: Any) -> list[Status]:
        self._seen(msg)
        a = self._route(header_frame_id(msg), topic, msg)
        return [] if a is None else self._judged(a, a.on_joint_state(topic, msg)) + self._close_old()

    def on_summary(self, topic: str, msg: Any) -> list[Status]:
        self._seen(msg)
        try:
            s = decode(topic, msg)
        except InputError as exc:
            self._errors += 1
            return [self._new(self.scenario)._error(topic, exc, header_stamp_ns(msg))]
        a = self._route(s.run_id or header_frame_id(msg), topic, msg, s.scenario_id)
        if a is None:
            return []
        sc = self.scenarios.get(s.scenario_id)
        if sc is not None and (a.scenario is None or a.scenario.id != sc.id):
            self._bind(a, sc)
        return self._judged(a, a.on_summary(topic, msg)) + self._close_old()

    def poll(self) -> list[Status]:
        out: list[Status] = []
        for a in list(self.runs.values()):
            out += self._judged(a, a.poll())
        return out

    def finish(self) -> list[Status]:
        out: list[Status] = []
        for a in list(self.runs.values()):
            out += self._judged(a, a.finish())
        return out

    def unassessed(self) -> list[Status]:
        return [s for a in self.runs.values() for s in a.unassessed()]

    def _seen(self, msg: Any) -> None:
        stamp = header_stamp_ns(msg)
        if stamp is not None and stamp > self.last_stamp_ns:
            self.last_stamp_ns = stamp

    def verdict(self) -> dict[str, Any]:
        """The verdict of the run judged last, with the level of every open run (``runs``)."""
        a = self._last_judged or self._current() or self._new(self.scenario)
        v = a.verdict()
        v["runs"] = {rid: r.verdict()["level"] for rid, r in self.runs.items()}
        return v


def _clock_ns(msg: Any) -> int | None:
    """Stamp (ns) of a rosgraph_msgs/Clock message, None without one."""
    c = getattr(msg, "clock", None)
    if c is None:
        return None
    return int(c.sec) * 1_000_000_000 + int(getattr(c, "nanosec", getattr(c, "nanosecond", 0)))


def make_assessor(follow: str = "next", **kwargs: Any) -> GraphAssessor | ConcurrentAssessor:
    """The assessor of a follow mode: ``next``/``each`` a :class:`GraphAssessor`, ``all`` a :class:`ConcurrentAssessor`."""
    if follow == "all":
        if kwargs.pop("run_id", None) is not None:
            raise InputError("run_id", "set", "empty with follow = 'all' (every run is followed)")
        return ConcurrentAssessor(**kwargs)
    return GraphAssessor(follow=follow, **kwargs)
