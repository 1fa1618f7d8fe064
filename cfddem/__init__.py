"""cfddem: the unresolved CFD-DEM reference (OpenFOAM VANS + LIGGGHTS in one process).

  bash cfddem/build.sh                                  build cfddem/build/bin/cfddemFoam
  python -m cfddem run cases/A.yaml --out DIR [--set key=value ...] [--np N]
"""
__version__ = "0.1.0"
