"""File formats of the VRS: points.pts, trajectories, workcells, lights, device files, tasks."""
