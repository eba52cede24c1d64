"""Regenerate the shipped synthetic climate files (crosswind_traci/data/climate/, see its README.md).

    python analysis/make_climate_files.py [--out DIR]

Writes synthetic_year.csv.gz and storm.csv (default: into the shipped folder, replacing them).
"""
import argparse
from pathlib import Path

from _common import ROOT  # noqa: F401  (puts the repository on sys.path)
from crosswind_traci.studies.climate import (climate_dir, load_weibull, synthesise_storm, synthesise_year,
                                            write_anemometer_csv)


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default=None, help="output folder (default: the shipped climate folder)")
    a = p.parse_args(argv)
    folder = Path(a.out) if a.out else climate_dir()
    folder.mkdir(parents=True, exist_ok=True)
    write_anemometer_csv(synthesise_year(load_weibull()), folder / "synthetic_year.csv.gz")
    write_anemometer_csv(synthesise_storm(), folder / "storm.csv")
    print(f"wrote {folder / 'synthetic_year.csv.gz'} and {folder / 'storm.csv'}")


if __name__ == "__main__":
    main()
