"""The study: the job graph that trains, evaluates and reports, locally, in processes or on Ray."""
