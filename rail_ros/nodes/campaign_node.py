"""campaign_node: a campaign's samples run one after another through the running graph (docs/campaign.md).

The node reads the tasks :func:`rail_ros.campaign_graph.run_campaign_graph` wrote (the pool
runner's plain-data tasks, :func:`rail_campaign.runner.task_for`) and, for each sample in
turn: gives it a run id (``<sample_id>-<8 hex>``), sets ``ltd_node``'s parameters
``scenario_yaml``, ``run_id`` and ``params_yaml`` (the sample's LTD overrides: the sampled
traction cut rate) through its parameter service and calls its ``~/run`` (ltd_node then
publishes the scenario on ``/scenario`` and streams the run under that id); waits, bounded by
``run_timeout_s``, for the run's ``/ltd/summary``, the ``/mb/summary`` and ``/twin/summary``
of the stages that have a node in the graph, and the assess node's ``/diagnostics``
verdict of each of them (after which the run is final and the next may start: one run in
flight at a time, so the nodes never mix runs); then writes the sample's dataset row
atomically into the campaign directory (:func:`rail_ros.campaign_graph.sample_row`,
:func:`rail_campaign.dataset.write_part`). A sample whose run fails or times out gets its
error in its row and the campaign goes on. With ``lcf_sources`` the cut-alone and
brake-alone LTD runs are library calls in this node, run while the MB node works.
The node ends (exit 0) after the last task; exit 1 if the graph never became ready.
"""
from __future__ import annotations

import json
import threading
import time
from pathlib import Path
from typing import Any, Callable

from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.srv import SetParameters
from rclpy.parameter import Parameter
from std_srvs.srv import Trigger

from rail_campaign.dataset import write_part
from rail_campaign.runner import campaign_logger
from rail_campaign.stages import StageContext, lcf_sources_stage
from rail_core.errors import InputError, read_text
from rail_core.scenario import Scenario

from ..campaign_graph import SummaryLTD, sample_row
from ..convert import status_values
from ..node_main import GraphNode, node_main
from ..params import ParamSpec, declare, positive
from ..qos import qos_profile
from ..summary import RunSummary, decode
from ..topics import TOPICS, new_run_id

STAGE_TOPICS = {"ltd": "/ltd/summary", "mb": "/mb/summary", "twin": "/twin/summary"}


def load_tasks(path: str) -> dict[str, Any]:
    """The tasks file (InputError naming ``tasks_file`` if it is not one)."""
    if not path:
        raise InputError("tasks_file", path, "the JSON file of a campaign's tasks (rail_ros.campaign_graph)")
    try:
        d = json.loads(read_text("tasks_file", path, "a JSON file in UTF-8"))
    except ValueError as exc:
        raise InputError("tasks_file", path, f"JSON ({exc})") from None
    if not isinstance(d, dict) or not isinstance(d.get("tasks"), list):
        raise InputError("tasks_file", path, "a JSON object with a list 'tasks'")
    return d


class CampaignNode(GraphNode):
    """Drives ltd_node through a campaign's samples and writes one dataset row per sample."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("campaign_node", **kwargs)

        def out_dir(v: str) -> None:
            if not v or not Path(v).is_dir():
                raise InputError("out", v, "an existing campaign directory (rail_campaign.dataset.prepare_dir)")

        self.params = declare(self, [
            ParamSpec("tasks_file", "", "JSON of the campaign's tasks (written by rail_ros.campaign_graph)"),
            ParamSpec("out", "", "campaign directory: one Parquet part per sample is written there", out_dir),
            ParamSpec("run_timeout_s", 900.0, "bound of one sample's run: summaries and verdicts (s)",
                      positive("run_timeout_s", "s")),
            ParamSpec("start_timeout_s", 120.0, "bound of the wait for the graph's nodes (s)",
                      positive("start_timeout_s", "s")),
            ParamSpec("ltd_node", "ltd_node", "name of the LTD node (its parameters and ~/run service)"),
        ])
        data = load_tasks(str(self.params["tasks_file"]))
        self.tasks: list[dict[str, Any]] = data["tasks"]
        self.skipped: dict[str, str] = dict(data.get("skipped_stages") or {})
        self.out = Path(str(self.params["out"]))
        self.file_log = campaign_logger(self.out)          # DIR/_campaign/log.txt, one line per sample as the pool writes
        self._cond = threading.Condition()
        self._summaries: dict[tuple[str, str], RunSummary] = {}
        self._verdicts: dict[tuple[str, str], list[str]] = {}
        for topic in STAGE_TOPICS.values():
            self.create_subscription(DiagnosticArray, TOPICS[topic].relative,
                                     lambda m, t=topic: self._on_summary(t, m), qos_profile(topic))
        self.create_subscription(DiagnosticArray, TOPICS["/diagnostics"].relative, self._on_diagnostics,
                                 qos_profile("/diagnostics"))
        ltd = str(self.params["ltd_node"])
        self._set_params = self.create_client(SetParameters, f"{ltd}/set_parameters")
        self._run = self.create_client(Trigger, f"{ltd}/run")
        self._stopping = threading.Event()
        self._done = threading.Event()
        self.rows: list[dict[str, Any]] = []
        self.run_id = ""                            # the run of the sample in progress
        self._worker = threading.Thread(target=self._work, name="campaign", daemon=True)
        self._worker.start()

    # -- GraphNode
    def finished(self) -> bool:
        return self._done.is_set()

    def stop(self, executor: Any) -> None:
        self._stopping.set()
        with self._cond:
            self._cond.notify_all()
        self._worker.join(timeout=60.0)

    # -- callbacks (executor thread): store, wake the worker
    def _on_summary(self, topic: str, msg: Any) -> None:
        try:
            s = decode(topic, msg)
        except InputError as exc:
            self.get_logger().warning(f"{topic}: {exc}")
            return
        with self._cond:
            self._summaries[(topic, s.run_id)] = s
            self._cond.notify_all()

    def _on_diagnostics(self, msg: Any) -> None:
        with self._cond:
            for st in msg.status:
                kv = status_values(st)
                run, topic = kv.get("run_id"), kv.get("topic")
                if run and topic in STAGE_TOPICS.values():
                    self._verdicts.setdefault((topic, run), []).append(str(st.name))
            self._cond.notify_all()

    # -- worker thread
    def _wait(self, cond: Callable[[], bool], deadline: float) -> bool:
        with self._cond:
            while not cond():
                left = deadline - time.monotonic()
                if left <= 0 or self._stopping.is_set():
                    return bool(cond())
                self._cond.wait(min(left, 0.2))
        return True

    def _call(self, client: Any, request: Any, deadline: float) -> Any:
        while not client.service_is_ready():
            if time.monotonic() > deadline or self._stopping.wait(0.05):
                return None
        fut = client.call_async(request)
        done = threading.Event()
        fut.add_done_callback(lambda _f: done.set())
        while not done.wait(0.05):
            if time.monotonic() > deadline or self._stopping.is_set():
                fut.cancel()
                return None
        return fut.result()

    def _graph_ready(self, stages: set[str], deadline: float) -> bool:
        """ltd_node's services, and every stage node publishing its summary and subscribed to its LTD inputs."""
        pubs = {"diagnostics": 1, **{TOPICS[STAGE_TOPICS[s]].relative: 1 for s in stages if s != "ltd"}}
        subs = {"ltd/couplings": 1 + len(stages & {"mb", "twin"}), "ltd/vehicles": 1 + len(stages & {"mb"}),
                "ltd/summary": 2 + len(stages & {"mb", "twin"})}        # + assess_node, + this node (summary)
        ns = self.get_namespace().rstrip("/")
        while time.monotonic() < deadline and not self._stopping.is_set():
            if (self._set_params.service_is_ready() and self._run.service_is_ready()
                    and all(self.count_publishers(f"{ns}/{t}") >= n for t, n in pubs.items())
                    and all(self.count_subscribers(f"{ns}/{t}") >= n for t, n in subs.items())):
                return True
            time.sleep(0.1)
        return False

    def _start_run(self, task: dict[str, Any], run_id: str, deadline: float) -> str | None:
        """Set ltd_node's parameters and call its ~/run; None when it runs, else the reason."""
        sc_yaml = task["columns"].get("scenario_yaml") or Scenario.from_dict(task["scenario"]).to_yaml()
        req = SetParameters.Request()
        req.parameters = [Parameter("scenario_file", Parameter.Type.STRING, "").to_parameter_msg(),
                          Parameter("scenario_yaml", Parameter.Type.STRING, sc_yaml).to_parameter_msg(),
                          Parameter("run_id", Parameter.Type.STRING, run_id).to_parameter_msg(),
                          Parameter("params_yaml", Parameter.Type.STRING,
                                    json.dumps(task["overrides"], sort_keys=True)).to_parameter_msg()]
        res = self._call(self._set_params, req, deadline)
        if res is None:
            return "ltd_node parameters could not be set (no answer)"
        bad = [r.reason for r in res.results if not r.successful]
        if bad:
            return "ltd_node refused the parameters: " + "; ".join(bad)
        while True:
            r = self._call(self._run, Trigger.Request(), deadline)
            if r is None:
                return "ltd_node ~/run did not answer"
            if r.success:
                return None
            if "in progress" not in r.message or self._stopping.wait(0.5) or time.monotonic() > deadline:
                return f"ltd_node ~/run refused: {r.message}"

    def _work(self) -> None:
        log = self.get_logger()
        try:
            stages = {"ltd"} | {s for t in self.tasks for s in t["options"]["stages"] if s in STAGE_TOPICS} \
                - set(self.skipped)
            if not self._graph_ready(stages, time.monotonic() + float(self.params["start_timeout_s"])):
                if not self._stopping.is_set():
                    log.error(f"the graph's nodes ({sorted(stages)}, assess_node) did not appear within "
                              f"{self.params['start_timeout_s']:g} s")
                    self.exit_code = 1
                return
            n = len(self.tasks)
            for k, task in enumerate(self.tasks, 1):
                if self._stopping.is_set():
                    return
                row = self._sample(task)
                if row is None:                 # stopped mid-sample: no row, a re-run does it again
                    return
                write_part(self.out, row)
                self.rows.append(row)
                self.file_log.info("%s %s %.2fs df_irs=%s run %s%s", row["sample_id"], row["status"], row["wall_s"],
                                   row.get("df_irs"), self.run_id or "-", "" if row["status"] == "ok"
                                   else " " + str(row["error"]).splitlines()[0])
                msg = (f"sample {row['sample_id']} ({k}/{n}): {row['status']} in {row['wall_s']:.1f} s, "
                       f"df_irs={row.get('df_irs')}, mb {row.get('mb_status')}, twin {row.get('twin_status')}")
                if row["status"] == "ok":           # one call site per severity (rclpy refuses a change)
                    log.info(msg)
                else:
                    log.warning(f"{msg}: {str(row['error']).splitlines()[0]}")
        except Exception as exc:  # noqa: BLE001 - never die silently
            log.error(f"campaign worker failed: {type(exc).__name__}: {exc}")
            self.exit_code = 1
        finally:
            self._done.set()

    def _sample(self, task: dict[str, Any]) -> dict[str, Any] | None:
        t0 = time.perf_counter()
        opts = task["options"]
        sid = task["columns"]["sample_id"]
        self.run_id = ""
        if task.get("error"):
            return sample_row(task, None, None, None, self.skipped, wall_s=time.perf_counter() - t0)
        timeout = float(self.params["run_timeout_s"])
        deadline = time.monotonic() + timeout
        run_id = self.run_id = new_run_id(sid)
        present = [s for s in ("mb", "twin") if s in opts["stages"] and s not in self.skipped]
        summaries: dict[str, RunSummary | None] = {"ltd": None, "mb": None, "twin": None}
        error = self._start_run(task, run_id, deadline)
        sources: list[Any] = []
        src_thread: threading.Thread | None = None
        if error is None:
            key = ("/ltd/summary", run_id)
            if self._wait(lambda: key in self._summaries, deadline):
                summaries["ltd"] = self._summaries.pop(key)
            else:
                error = f"timeout: no /ltd/summary of run {run_id} within {timeout:g} s"
        if self._stopping.is_set():
            return None
        ltd = summaries["ltd"]
        if ltd is not None and opts["lcf_sources"] and ltd.labels.get("status") != "failed":
            src_thread = threading.Thread(target=self._lcf_sources, args=(task, ltd, sources), daemon=True)
            src_thread.start()                # the extra LTD runs of --lcf-sources, while the MB node works
        if ltd is not None:
            for stage in present:
                key = (STAGE_TOPICS[stage], run_id)
                if self._wait(lambda: key in self._summaries, deadline):
                    summaries[stage] = self._summaries.pop(key)
                elif not self._stopping.is_set():
                    error = f"timeout: no /{stage}/summary of run {run_id} within {timeout:g} s"
            topics = [STAGE_TOPICS[s] for s in ("ltd", *present) if summaries[s] is not None]
            if not self._wait(lambda: all((t, run_id) in self._verdicts for t in topics), deadline) \
                    and not self._stopping.is_set():
                self.get_logger().warning(f"run {run_id}: no assess_node verdict of "
                                          f"{[t for t in topics if (t, run_id) not in self._verdicts]} "
                                          f"within {timeout:g} s")
        if src_thread is not None:
            src_thread.join()
        if self._stopping.is_set():
            return None
        with self._cond:
            for t in STAGE_TOPICS.values():
                self._verdicts.pop((t, run_id), None)
        return sample_row(task, ltd, summaries["mb"], summaries["twin"], self.skipped, error,
                          wall_s=time.perf_counter() - t0, lcf_sources=sources[0] if sources else None)

    @staticmethod
    def _lcf_sources(task: dict[str, Any], ltd: RunSummary, out: list[Any]) -> None:
        try:
            opts = task["options"]
            sc = Scenario.from_dict(task["scenario"], where=task["columns"]["sample_id"])
            ctx = StageContext(scenario=sc, overrides=task["overrides"], solve_position=opts["solve_position"],
                               plcf_option=opts["plcf_option"], options=opts, ltd=SummaryLTD(ltd.values))
            out.append(lcf_sources_stage(ctx))
        except Exception as exc:  # noqa: BLE001 - recorded in the row as the pool runner would
            out.append(exc)


def main(args: list[str] | None = None) -> None:
    """``ros2 run rail_safety campaign_node`` (started by ``rail-safety campaign run --via-graph``)."""
    node_main(CampaignNode, "campaign_node", args)


if __name__ == "__main__":
    main()
