"""Run files of the DLM/FD solver: ParaView output (vtk), checkpoints, the progress line."""
