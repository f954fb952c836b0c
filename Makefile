# Two entry points do all set-up on a fresh machine: `make run` and `make test`.
PY      ?= python3
VENV    := .venv
BIN     := $(VENV)/bin
STAMP   := $(VENV)/.installed
export AMENT_PREFIX_PATH := $(abspath $(VENV))
# numba caches compiled kernels where the CLI does (rail_core/jit.py: $$NUMBA_CACHE_DIR,
# default ~/.cache/rail_safety/numba): one cache for make and rail-safety

.PHONY: install browser run test bench clean

$(STAMP): requirements.txt constraints.txt setup.py setup.cfg package.xml rail_ros/ament_layout.py
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/pip install -q pip==26.3
	$(BIN)/pip install -q -r requirements.txt -c constraints.txt
	$(BIN)/pip install -q --no-deps --no-build-isolation -e .
	$(BIN)/python -m rail_ros.ament_layout $(VENV) > /dev/null
	touch $(STAMP)

install: $(STAMP)

# the main job: a dozen existing-wagon samples (campaigns/smoke.yaml) with every stage that exists, through one
# ROS 2 node graph recorded to a bag (out/smoke/_graph/NNN/bag), then the campaign report, whose path is the last
# line. Exit 1 of the run = some samples failed (recorded in their rows): the report is still written. A re-run
# resumes: finished samples are skipped.
run: $(STAMP)
	ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST $(BIN)/rail-safety campaign run campaigns/smoke.yaml --out out/smoke \
	  --via-graph || [ $$? -eq 1 ]
	$(BIN)/rail-safety campaign report out/smoke

# headless Chromium (Debian package) for the campaign report's browser test; installed when root
browser:
	@command -v chromium >/dev/null 2>&1 || { [ "$$(id -u)" = 0 ] && \
	  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null; } || \
	  echo "note: chromium not installed: the report's browser test will be skipped"

test: $(STAMP) browser
	$(BIN)/python -m pytest -q test

bench: $(STAMP)
	$(BIN)/rail-safety bench ltd

clean:
	rm -rf $(VENV) out .cache build *.egg-info
