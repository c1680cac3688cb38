"""The paper's study: reproduction, sweeps, load statistics, reports and plots.

The paper's study: the reproduction and its sweeps (`paper`), load statistics (`loads`),
reports and plots (`report`, `hull_report`), shared set-ups (`experiments`) and the
process / Ray backends of the sweeps (`backends`).
"""
