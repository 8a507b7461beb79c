# Figures of the paper drop, included by the top-level Makefile (`-include viz/figures.mk`).
#   make figures                      render $(FIG_RUN) into $(FIG_DIR)
#   make figures FIG_STEPS=0,10,-1 FIG_ZSCALE=5
# The run itself is not made here: produce out/paper_drop-nem/ with the solver first.
FIG_RUN    ?= out/paper_drop-nem/series.pvd
FIG_DIR    ?= reports/figures
FIG_STEPS  ?= 0,-1
FIG_ZSCALE ?= 1
VIZ_PY     ?= .venv/bin/python

# The drop impact (study "impact" writes out/drop_impact-nem/): make impact-figures
IMPACT_RUN   ?= out/drop_impact-nem/series.pvd
IMPACT_DIR   ?= reports/figures/impact
IMPACT_STEPS ?= 0,5,10,20,40,-1

.PHONY: figures impact-figures viz-deps

viz-deps:
	sh viz/install_system_deps.sh

figures: viz-deps $(FIG_RUN)
	$(VIZ_PY) viz/velocity.py $(FIG_RUN) --out $(FIG_DIR) --steps $(FIG_STEPS) --zscale $(FIG_ZSCALE)
	$(VIZ_PY) viz/orientation.py $(FIG_RUN) --out $(FIG_DIR) --steps $(FIG_STEPS) --zscale $(FIG_ZSCALE)
	$(VIZ_PY) viz/free_surface.py $(FIG_RUN) --out $(FIG_DIR)
	$(VIZ_PY) viz/revolve.py $(FIG_RUN) --out $(FIG_DIR) --steps -1 --field speed --zscale $(FIG_ZSCALE)
	$(VIZ_PY) viz/revolve.py $(FIG_RUN) --out $(FIG_DIR) --steps -1 --field lambda1 --zscale $(FIG_ZSCALE)
	$(VIZ_PY) viz/animate.py $(FIG_RUN) --out $(FIG_DIR) --field speed --zscale $(FIG_ZSCALE)

impact-figures: viz-deps $(IMPACT_RUN)
	$(VIZ_PY) viz/velocity.py $(IMPACT_RUN) --out $(IMPACT_DIR) --steps $(IMPACT_STEPS) --every 2
	$(VIZ_PY) viz/velocity.py $(IMPACT_RUN) --out $(IMPACT_DIR) --steps $(IMPACT_STEPS) --every 2 --field pressure
	$(VIZ_PY) viz/free_surface.py $(IMPACT_RUN) --out $(IMPACT_DIR) --steps ::4 --equal
	$(VIZ_PY) viz/revolve.py $(IMPACT_RUN) --out $(IMPACT_DIR) --steps 10,-1 --field speed
	$(VIZ_PY) viz/animate.py $(IMPACT_RUN) --out $(IMPACT_DIR) --field speed
	$(VIZ_PY) viz/animate.py $(IMPACT_RUN) --out $(IMPACT_DIR) --field pressure
