"""Analysis: FCD replay metrics, figures and the study report."""
