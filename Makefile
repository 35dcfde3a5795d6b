# The README's two commands: `make run` (demo campaign + report) and `make test`.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-$(shell cat pyproject.toml | sha1sum | cut -c1-12)

.PHONY: install test verify run bench clean test-slurm test-browser reference-case-page adaptive-page \
  reference-case-snapshots \
  reproduction-page precision-records precision-page psm-interior-figure

install: $(STAMP)

$(STAMP): pyproject.toml
	@test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test,dask,cuda]'
	@rm -f $(VENV)/.installed-*
	@touch $@

test: install
	$(BIN)/python -m pytest -q

# A single-node SLURM cluster on localhost (Debian's slurmctld, slurmd, munge; tools/slurm-local.sh),
# the tests marked slurm against it, and the cluster stopped again whatever they gave.
SLURM_DIR ?= /tmp/clog-slurm
test-slurm: install
	CLOG_SLURM_DIR=$(SLURM_DIR) tools/slurm-local.sh up
	SLURM_CONF=$(SLURM_DIR)/slurm.conf $(BIN)/python -m pytest -q -m slurm; \
	  status=$$?; CLOG_SLURM_DIR=$(SLURM_DIR) tools/slurm-local.sh down; exit $$status

# The report in headless Chromium (Debian's package) driven by Playwright for Python.
BROWSER_STAMP := $(VENV)/.browser-$(shell cat pyproject.toml | sha1sum | cut -c1-12)
test-browser: install $(BROWSER_STAMP)
	$(BIN)/python -m pytest -q -m browser

$(BROWSER_STAMP): pyproject.toml
	@command -v chromium >/dev/null || { apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends chromium >/dev/null; }
	$(BIN)/python -m pip install --quiet -e '.[test,dask,cuda,browser]'
	@rm -f $(VENV)/.browser-*
	@touch $@

verify: install
	$(BIN)/python -m pytest -q -m slow

run: install
	$(BIN)/clog run campaigns/demo.yaml --workers 2
	$(BIN)/clog report runs/demo

# docs/reference-case.md from the committed trial records (each store collected first), the
# stand-alone arch-hold records (clog verify --only dem) and campaigns/reference-case/study.yaml.
# records/reproduction-reference: its φ̄ 0.07 point is the paper-tier reference case (study.yaml)
REFCASE_STORES := $(wildcard records/reference-case-*) records/reproduction-reference
reference-case-page: install
	@for s in $(REFCASE_STORES); do ls $$s/trials/*.json >/dev/null 2>&1 || continue; \
	  $(BIN)/clog collect $$s || exit 1; done
	mkdir -p docs/reference-case
	$(BIN)/clog verify --only dem --json docs/reference-case/dem-verify.json >/dev/null
	$(BIN)/python -m analysis.reference_case campaigns/reference-case/study.yaml \
	  --arch-json docs/reference-case/dem-verify.json \
	  --rule-json docs/reference-case/sharing-rule-forces.json --doc docs/reference-case.md

# The particle series the reference-case page's deposit figures are drawn from: a replay of each
# recorded trial the study's `snapshots` list names (clog trial --particles), only those missing
# (~20-35 min each on one thread at the screening tier); then `make reference-case-page`.
reference-case-snapshots: install
	$(BIN)/python -m analysis.snapshots campaigns/reference-case/study.yaml | while read -r cmd; do \
	  echo "$$cmd"; NUMBA_NUM_THREADS=1 $(BIN)/$$cmd || exit 1; done

# docs/reproduction.md from the committed reproduction records (each store with trial records is
# collected first; a claim whose campaigns have none reads "no data") and the claims file.
# the reproduction stores, and the reference-case study's paper-tier stores (claim 1's scene, with
# this solver's and the paper's code's sharing rule)
REPRO_STORES := $(wildcard records/reproduction-*) records/reference-case-paper \
  records/reference-case-paper-tclb-mapping
# The NEBB interior mass drift against the other solid operators and lbmpy (docs/design.md §8 item 13)
psm-interior-figure: install
	$(BIN)/clog verify --case psm_interior_cases --plots docs/verification

reproduction-page: install
	@for s in $(sort $(REPRO_STORES) $(REFCASE_STORES)); do ls $$s/trials/*.json >/dev/null 2>&1 || continue; \
	  $(BIN)/clog collect $$s || exit 1; done
	$(BIN)/python -m analysis.reproduction $(REPRO_STORES) --claims campaigns/reproduction/claims.yaml \
	  --local campaigns/reproduction/local --doc docs/reproduction.md

# docs/clogging-level-check.md: issue 12's clogging-level check of the tiers from the committed
# records of campaigns/tier-check-v2/{paper,standard,screening}.yaml and the paper-tier pilot that
# chose its stop D̄ (each collected first).
TIERCHECK_STORES := records/tier-check-v2-pilot-paper records/tier-check-v2-paper \
  records/tier-check-v2-standard records/tier-check-v2-screening
tier-check-page: install
	@stores=; for s in $(TIERCHECK_STORES); do ls $$s/trials/*.json >/dev/null 2>&1 || continue; \
	  $(BIN)/clog collect $$s || exit 1; stores="$$stores $$s"; done; \
	echo "python -m analysis.tiers$$stores --doc docs/clogging-level-check.md"; \
	$(BIN)/python -m analysis.tiers $$stores --doc docs/clogging-level-check.md \
	  --note "$$(cat campaigns/tier-check-v2/NOTE.md)"

# docs/adaptive-sampling.md and its figure: adaptive φ̄ sampling against the paper's grid on the
# synthetic-logistic model (200 simulated campaigns per shape, in-process; minutes on one core).
adaptive-page: install
	$(BIN)/python -m analysis.adaptive_study --doc docs/adaptive-sampling.md

# docs/precision-records.json: the two f32 bars a tier must clear before it runs in single precision,
# and docs/precision-control.json: the outcome bar applied to f64 against f64 with St x (1 + 1e-12)
# (solver/verification/precision.py; about 40 + 30 min on one core). A failed bar (exit 1) is a
# result, so the control still runs after it.
precision-records: install
	-NUMBA_NUM_THREADS=1 $(BIN)/clog verify --case f32_mass_drift --case f32_outcomes \
	  --json docs/precision-records.json
	NUMBA_NUM_THREADS=1 $(BIN)/clog verify --case f64_perturbed_outcomes --json docs/precision-control.json
	$(MAKE) precision-page

# docs/precision.md and its figure from those two records (seconds; no trial runs)
precision-page: install
	$(BIN)/python -m analysis.precision docs/precision-records.json docs/precision-control.json \
	  --doc docs/precision.md

bench: install
	$(BIN)/clog bench lbm

clean:
	rm -rf $(VENV) .numba_cache runs
