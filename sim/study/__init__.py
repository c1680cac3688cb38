"""The paper's study: reproduction, sweeps, load statistics, reports and plots.

The paper's study: the reproduction and its sweeps (`paper`), load statistics (`loads`),
run outputs and the hull's measurement (`report`, `hull_report`), the pictures (`plots`),
output directories (`outputs`), shared set-ups (`experiments`) and the process / Ray
backends of the sweeps (`backends`).
"""
