"""Figures of the paper reproduced from the model and the perception pipeline."""

from cavs_tasks.plots import model_plot

__all__ = ["model_plot"]
