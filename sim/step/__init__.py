"""The step: the kernel step, its integration, threads, buffers and the Python driver.

The step: the kernel step that orders every kernel (`world_step`), the structures its
kernels take (`state`), integration (`integrate`), the threaded kernels (`parallel`), buffer
capacities (`capacity`) and the Python driver that owns the state and calls the kernel step
(`driver`, `sim.Simulation`).
"""
