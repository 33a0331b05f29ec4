"""Fast MPC (thesis §3.3, Wang & Boyd 2010): QP data, the compiled barrier
solver, an OSQP backend and the benchmark."""
