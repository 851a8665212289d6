"""The rollout layer: a policy driven over seeds or critical-scenario samples, here or in worker processes.

``episode.py`` drives one episode (and a simulation's worth of them, ``drive``), ``samples.py`` plays one
scenario sample and judges it against UN R157's competent driver, ``pool.py`` runs tasks in spawned
worker processes (libsumo runs one simulation a process) with the results in order, and ``runner.py``
puts them together: every episode of a list of seeds, every sample of a list, in N workers with the
tables of one. Evaluation, model selection, the critical scenarios, the study and the scripts drive
policies through it; env/ is the Gym environment alone.
"""
