"""Every figure the package draws, each drawn only when asked for (matplotlib loads on use).

- :mod:`cavs_tasks.plots.model_plot`: Fig. 7, r_img against the deformation (``model-plot``);
- :mod:`cavs_tasks.plots.run`: Fig. 11, a run's r_img at every frame (``run --plot``, ``inspect``);
- :mod:`cavs_tasks.plots.campaign`: a campaign's success by drawn parameter (``campaign``).
"""
