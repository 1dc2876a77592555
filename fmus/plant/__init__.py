"""The Exudyn plant as an FMI 2.0 co-simulation FMU (pythonfmu): see build.py, plant_fmu.py."""
