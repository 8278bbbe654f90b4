# dembench — the two set-up commands of README.md, and the jobs later issues extend.
PYTHON ?= python3
VENV   ?= .venv
PY      = $(VENV)/bin/python
export NUMBA_NUM_THREADS ?= 1

.PHONY: parallel-20000-seeds paper-code-beds drift model-reference emulate emulate-quick emulate-check emulate-sharing node-study cache-study weak-replicated parallel-seeds paper-protocol threshold-bed results hertz-radius-life resolver-cost-octant superquadric-study peer-blocky reliability install test test-long reproduce check-update tables parallel figures bench-search peer peer-ellipsoid resolver-cost resolver-accuracy timestep skin resting bed-stability impact representation model clean

install: $(VENV)/bin/activate
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[dev]'

$(VENV)/bin/activate:
	$(PYTHON) -m venv $(VENV)

# A user's own commands write into runs/ ($DEMBENCH_RESULTS: dembench/paths.py); only the targets that define
# the committed reference write into results/.
REFERENCE_TARGETS = tables paper-protocol paper-code-beds parallel-20000-seeds threshold-bed parallel weak-replicated parallel-seeds emulate \
	emulate-quick emulate-check emulate-sharing node-study cache-study figures check-update model-reference \
	drift memory
$(REFERENCE_TARGETS): export DEMBENCH_RESULTS := results

# The test suite (one worker per core; the end-to-end `long` tests are in test-long), then the performance
# gate on timing ratios (bands: results/baseline/ratios.toml), measured after the suite on a quiet machine.
test:
	@echo "== the numba kernels, compiled once in parallel before the workers need them (dembench compile)"
	$(VENV)/bin/dembench compile
	@echo "== tests: physics, geometry, searches, MPI, the CLI (pytest -m 'not long', one worker per core)"
	$(PY) -m pytest -q -n auto -m "not long"
	@echo "== the performance gate: 7 timing ratios against results/baseline/ratios.toml (seconds)"
	$(VENV)/bin/dembench check --quick

# The end-to-end tests: every hostile input of the reliability catalogue, a sweep table and figures from the
# shipped beds, a sweep under mpiexec, a slowed kernel failing the gate (one process: it times ratios).
test-long:
	@echo "== long tests: whole commands end to end (pytest -m long)"
	$(PY) -m pytest -q -m long

# Re-measure the bands of `dembench check` on this machine (commit results/baseline/ratios.toml after).
check-update:
	$(VENV)/bin/dembench check --quick --update

# The paper's serial Tables 1-5 (issue 6): the sweeps of experiments/paper_serial.toml and its seeds 2 and 3
# (paper_serial_seeds.toml; both resume: delete results/paper_serial.csv to remeasure) and the five tables
# under results/tables/.
tables:
	$(VENV)/bin/dembench sweep --spec experiments/paper_serial.toml
	$(VENV)/bin/dembench sweep --spec experiments/paper_serial_seeds.toml
	for k in 1 2 3 4 5; do $(VENV)/bin/dembench table $$k > /dev/null; done

# Like-for-like beds (issue 21, item 2): the serial ellipsoid points again on beds of the paper code's
# deposition (bench/beds.py protocol 2), beside the same points on ours in RESULTS.md (make results).
paper-protocol:
	$(VENV)/bin/dembench sweep --spec experiments/paper_protocol.toml

# The paper code's own four settled ellipsoid beds (issue 32, item 4), shipped as protocol 3 (imported by
# experiments/import_paper_code_beds.py), timed like the serial study: results/paper_code_beds.csv (resumes).
paper-code-beds:
	$(VENV)/bin/dembench sweep --spec experiments/paper_code_beds.toml

# A bed deposited under the paper code's contact thresholds and one without (issue 21, item 6): the contacts
# each keeps (results/threshold_bed.csv; two processes, ~15 min here).
threshold-bed:
	$(PY) experiments/threshold_bed.py --n 150

# Between-sitting drift (issue 32, item 2): experiments/drift.toml's points as a sitting of their own (~3 min)
# into results/drift.csv; run it at least three times, 30 minutes or more apart, then make results.
# Peak resident set of 10^6 ellipsoids stepping on one rank (three runs, ~1 min each): results/memory.csv.
memory:
	$(PY) experiments/memory_study.py --scene experiments/million_ellipsoids.toml --out results/memory.csv

drift:
	$(VENV)/bin/dembench sweep --spec experiments/drift.toml --out results/drift.csv \
		--experiment drift-$$(date -u +%Y%m%dT%H%M%S)

# Strong and weak scaling on 1 and 2 ranks (issue 8): the sweeps of experiments/parallel_strong.toml and
# parallel_weak.toml (they resume) and Tables 6 and 7 under results/tables/.
parallel:
	$(VENV)/bin/dembench sweep --spec experiments/parallel_strong.toml
	$(VENV)/bin/dembench sweep --spec experiments/parallel_weak.toml
	$(VENV)/bin/dembench table 6 > /dev/null
	$(VENV)/bin/dembench table 7 > /dev/null

# Weak scaling with the same work on every rank (issue 21): one mirror copy of the CG bed per rank's block
# (bench/beds.py replicated_bed), three bed seeds at CG 150; results/parallel_weak_replicated.csv (resumes).
weak-replicated:
	$(VENV)/bin/dembench sweep --spec experiments/parallel_weak_replicated.toml
	$(VENV)/bin/dembench sweep --spec experiments/parallel_weak_replicated_seeds.toml

# Strong scaling on the 20,000-body beds of seeds 2 and 3, fast resolvers (issue 32, item 4; ~15 min here):
# results/parallel_strong_20000_seeds.csv (resumes), read beside parallel_strong.csv's seed-1 rows.
parallel-20000-seeds:
	$(VENV)/bin/dembench sweep --spec experiments/parallel_strong_20000_seeds.toml

# Strong-scaling speedups over three bed seeds (issue 21): 500 bodies on 1 and 2 ranks, every shape, seeds
# 1-3; results/parallel_strong_seeds.csv (resumes).
parallel-seeds:
	$(VENV)/bin/dembench sweep --spec experiments/parallel_strong_seeds.toml

# The paper's scales on one core (issue 31): every sampled rank of Table 6's and Figs. 11-18's runs emulated
# (dembench emulate: each rank stepped with its halo, two at once; communication counted and modelled) into
# results/emulated_scale.csv (resumes), then Table 6 (emulated) and the figures. emulate-quick: one scale per
# shape (results/emulated_quick.csv). emulate-check: the emulation against real 2-rank runs on the 20,000 beds
# (results/emulate_check.csv).
emulate:
	$(VENV)/bin/dembench emulate --spec experiments/emulate_scale.toml
	$(VENV)/bin/dembench table 6 --emulated > /dev/null

emulate-quick:
	$(VENV)/bin/dembench emulate --spec experiments/emulate_quick.toml

emulate-check:
	$(VENV)/bin/dembench emulate --check --repeats 9

# The same emulated ranks alone and beside a second one (issue 31, item 4a): results/emulated_sharing.csv.
emulate-sharing:
	$(VENV)/bin/dembench emulate --spec experiments/emulate_sharing.toml

# One machine's strong and weak scaling on 1..P ranks, the emulation's and the model's predictions written
# before the multi-rank points are measured, and the comparison (results/node_model_check.csv). On a cluster
# node: make node-study DEMBENCH_MPIEXEC="srun --mpi=pmi2" (or a system MPI's mpiexec; MPI4PY_LIBMPI=its libmpi).
BUDGET ?= 480
node-study:
	$(VENV)/bin/dembench compile
	$(VENV)/bin/dembench node-study --budget $(BUDGET)

# Last-level cache misses per particle-step against CG under valgrind's callgrind cache simulation (issue 31,
# item 4b; Debian packages valgrind and gcc; about half an hour): results/cache_study.csv.
cache-study:
	$(PY) experiments/cache_study.py --out results/cache_study.csv

# Every figure (the paper's, redrawn, and ours) from the committed CSVs under results/; no simulation runs.
figures:
	$(VENV)/bin/dembench figures --from results --out results/figures

# results/RESULTS.md rendered from results/RESULTS.in.md and the CSVs: every number of its text computed
# (dembench/report/results_text.py); the test suite fails when the committed file is not what they give.
results:
	$(PY) -m dembench.report.results_text

# The paper's study reproduced from the shipped beds (no deposition): the serial, strong- and weak-scaling
# sweeps, Tables 1-7 and their figures, into REPRO (default reproduced/; the committed results/ are left as
# they are unless REPRO=results). Each sweep says its estimate first; it resumes when interrupted.
REPRO ?= reproduced
reproduce:
	$(VENV)/bin/dembench sweep --spec experiments/paper_serial.toml --out $(REPRO)/paper_serial.csv
	$(VENV)/bin/dembench sweep --spec experiments/paper_serial_seeds.toml --out $(REPRO)/paper_serial.csv
	$(VENV)/bin/dembench sweep --spec experiments/parallel_strong.toml --out $(REPRO)/parallel_strong.csv
	$(VENV)/bin/dembench sweep --spec experiments/parallel_weak.toml --out $(REPRO)/parallel_weak.csv
	for k in 1 2 3 4 5 6 7; do $(VENV)/bin/dembench table $$k --results $(REPRO) > /dev/null; done
	$(VENV)/bin/dembench figures --from $(REPRO)

# Every neighbor search and the peer libraries (install them: pip install -e '.[peers]') on the same inputs
# (issue 5); results/search_bench.csv and .md. Resumes: delete the CSV to remeasure everything.
bench-search:
	$(VENV)/bin/dembench bench-search --out results/search_bench.csv

# Contact resolution cost per candidate pair (spheres, yan2010, support) on the settled beds.
resolver-cost:
	rm -f results/resolver_cost.csv
	$(PY) experiments/resolver_cost.py --cg 500 --poly --out results/resolver_cost.csv
	$(PY) experiments/resolver_cost.py --cg 2000 --variants --poly --out results/resolver_cost.csv

# The Hertz radius held over a rolling contact's life against the local one (issue 21, item 8).
hertz-radius-life:
	rm -f results/hertz_radius_life.csv results/hertz_radius_energy.csv
	$(PY) experiments/hertz_radius_life.py --out results/hertz_radius_life.csv --energy-out results/hertz_radius_energy.csv

# The paper's poly-ellipsoid method (yan2010's octant pairs) beside the others, CG 500, in one process; two runs
# into one CSV for their spread (issue 21: measured on a noisier machine than resolver_cost.csv's).
resolver-cost-octant:
	rm -f results/resolver_cost_octant_pairs.csv
	for k in 1 2; do $(PY) experiments/resolver_cost.py --cg 500 --poly --run $$k --out results/resolver_cost_octant_pairs.csv; done

# Energy error and cost against the time step, elastic gases of ellipsoids and disks (issue 10).
timestep:
	rm -f results/timestep.csv
	$(PY) experiments/timestep_study.py --out results/timestep.csv

# Does a resting contact stay at rest? By resolver, grain size, aspect ratio and place (issue 10).
resting:
	rm -f results/resting.csv
	$(PY) experiments/resting_study.py --out results/resting.csv

# The performance model: calibrate communication on 2 ranks, then predict (issue 11), into runs/ (comm.csv,
# model.csv, model_validation.csv, model_loo.csv) from the committed measurements; MODEL_SPEC for other scales.
# model-reference: the same into the committed results/, then its Table 6 (10^6 and 150,000 bodies).
MODEL_SPEC ?= experiments/model.toml
model:
	$(VENV)/bin/mpiexec -n 2 -bind-to core $(PY) -m dembench.model.calibrate
	$(VENV)/bin/dembench model --spec $(MODEL_SPEC)

model-reference:
	$(VENV)/bin/mpiexec -n 2 -bind-to core $(PY) -m dembench.model.calibrate
	$(VENV)/bin/dembench model --spec $(MODEL_SPEC)
	$(VENV)/bin/dembench table 6 --model > /dev/null
	$(VENV)/bin/dembench table 6 --model --n 150000 > /dev/null

# The shape representation ladder: sphere, clumps of 1-16 spheres, the ellipsoid (issue 10; ~25 min)
representation:
	rm -f results/representation.csv
	$(PY) experiments/representation_study.py --out results/representation.csv

# Do elastic impacts keep their energy? By resolver, shape, pose, grain size and speed (issue 10).
impact:
	rm -f results/impact.csv
	$(PY) experiments/impact_study.py --out results/impact.csv

# Does a settled bed stay settled, at the origin and 10 cm from it? (the paper's explosion, issue 10)
bed-stability:
	rm -f results/bed_stability.csv
	$(PY) experiments/bed_stability.py --out results/bed_stability.csv

# Verlet skin and rebuild rule against cost and missed contacts, a rapid sphere flow (issue 10).
skin:
	rm -f results/skin.csv
	$(PY) experiments/skin_study.py --out results/skin.csv

# Accuracy of every ellipsoid resolver and its weaker variants against 50-digit references (issue 10).
resolver-accuracy:
	rm -f results/resolver_accuracy.csv
	$(PY) experiments/resolver_accuracy.py --out results/resolver_accuracy.csv

# The superquadric (issue 34): its resolver accuracy against the 50-digit references and its cost per pair on a
# settled bed beside the ellipsoid's, in one run each (a few minutes, plus the bed's deposition the first time).
superquadric-study:
	rm -f results/resolver_accuracy_superquadric.csv results/resolver_cost_superquadric.csv
	$(PY) experiments/superquadric_accuracy.py --out results/resolver_accuracy_superquadric.csv
	$(PY) experiments/resolver_cost.py --superquadric --cg 500 --out results/resolver_cost_superquadric.csv

# dembench on the peer ellipsoid scene (LIGGGHTS' superquadric figures are in the peer README).
peer-ellipsoid:
	$(PY) experiments/peer_ellipsoid.py --n 10,20 --dt 6e-6,1e-5 --reps 3 --out results/peer_ellipsoid.csv

# dembench beside LIGGGHTS with superquadrics on the blocky-grain peer scene (issue 34): needs a LIGGGHTS built
# by ../shared/peers/liggghts/build_sq.sh (apt-get install -y libboost-dev first), given as LIGGGHTS_SQ.
peer-blocky:
	rm -f results/peer_blocky.csv
	$(PY) experiments/peer_blocky.py --liggghts $(LIGGGHTS_SQ) --n 10 --reps 3 --out results/peer_blocky.csv

# dembench beside LIGGGHTS on the peer sphere scene (needs: apt-get install -y liggghts).
peer:
	$(PY) experiments/peer_liggghts.py --n 30 --reps 5 --out results/peer_liggghts.csv
	$(PY) experiments/peer_liggghts.py --n 40 --reps 5 --out results/peer_liggghts.csv

# Hostile inputs and faults, each tried as a user would (issue 18): results/reliability.csv and the counts.
reliability:
	$(PY) experiments/reliability.py --out results/reliability.csv

clean:
	rm -rf $(VENV) build *.egg-info .pytest_cache
	find dembench -name "*.nbi" -delete -o -name "*.nbc" -delete
