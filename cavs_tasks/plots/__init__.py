"""Figures of the paper reproduced from the model and the perception pipeline."""

__all__ = ["model_plot"]
