"""Parametric shapes of the aerodynamic coefficient curves, and the writer of their tables in ``data/aero/``.

``python -m crosswind_traci.physics.aero_shapes`` rewrites the four tables (``compact_car.csv``,
``box_truck.csv``, ``coach.csv``, ``light_van.csv``); a test checks that the shipped tables equal what
this module writes, so the tables and the documented shapes cannot drift apart. Schema and signs:
:mod:`crosswind_traci.physics.classes` (module docstring). beta is the relative yaw angle in degrees,
b = min(beta, 180 - beta) the angle folded about side-on flow (beta = 90); S is the smoothstep
3x^2 - 2x^3 on [0, 1]. Sources: docs/references.md, "Aerodynamics of road vehicles".

**Passenger car** (:class:`CarAeroShape`, :data:`COMPACT_CAR`; frontal-area basis, moments about
mid-wheelbase / the ground line). The seed paper gives its curves only as a figure (Fig. 3); the shapes
follow Hucho's ranges [L] (dCy/dbeta ~0.035-0.05 per deg, dCn/dbeta ~0.008-0.012 per deg about
mid-wheelbase, near-linear to 20-25 deg; Cy ~2-3 near 90 deg [E]; rolling moment ~0.3-0.5 x Cy [E]) with
a smooth, concave shape to 90 deg (no plateau followed by a climb)::

    Cy(b)  = integral_0^b s(x) dx, the slope s(x) piecewise linear through the knots
             (0, s0) (b_lin, s0) (b_knee, s_knee) (60, s_60) (90, 0):
             linear to b_lin, then concave (the slope falls monotonically), zero slope side-on
    Cn(b)  = e(b) Cy(b): the centre of pressure e(b) [wheelbases ahead of mid-wheelbase] is
             e0 = sn / s0 up to b_e (so that dCn/dbeta = sn there) and moves aft as
             e0 cos^p(90 (b - b_e) / (90 - b_e)) to mid-wheelbase side-on
    Cy(beta) = Cy(b),  Cn(beta) = Cn(b) for beta <= 90, -Cn(b) beyond (antisymmetric about side-on)
    Cl(b)  = k_l Cy(b)   (about the ground line, reference length = track)
    CL(b)  = CL0 + CL90 sin^2 b

Why this shape: Fig. 12's ratio between its 80 and 120 km/h thresholds (~22 / ~12 m/s; the car sees
~45 deg at the first, ~20 deg at the second) needs Cy(45) / Cy(20) ~1.6-1.7 rather than the ~2 of a
near-linear curve: a concave curve inside Hucho's ranges gives it, no plateau is needed
(docs/validation.md, "Calibration"). The centre-of-pressure migration keeps the yaw moment about the c.g.
rising to 70 deg, so Fig. 4 stays monotonic at 40 km/h (where the car sees up to 70 deg). The symmetry
about 90 deg for Cy and the antisymmetry for Cn are assumptions (a car's flow from behind is not measured
in the sources at hand).

**Box body** (:class:`BoxBodyShape`, :data:`BOX_BODY_SHAPES`: box truck, coach, light van; side-area
basis: reference area = side area, yaw reference length = body length, roll reference length = body
height, moment reference point mid-length on the ground line).

Side force, a soft minimum of a line and a plateau, then a gentle fall to the side-on value::

    Cy_rise(b) = ((s b)^-n + Cpk^-n)^(-1/n),       n = 8 (a knee at b_k = Cpk / s)
    Cy(b)      = Cy_rise(b) - (Cpk - C90) S((b - b_k) / (90 - b_k))
    Cy(beta)   = Cy(b)  (symmetric about 90 deg; Cy(180) = 0)

High-sided lorry / box van side force rises ~0.03-0.04 per deg to 30-40 deg, then levels at ~0.8-1.1 near
90 deg (side-area basis) [L] (Baker 1986, 1991; Coleman & Baker 1990); bus ~0.7-0.9 near 90 deg [E]. The
symmetry about 90 deg (flow from behind like flow from ahead) is an assumption: a box body is nearly
fore-aft symmetric in plan.

Yaw moment about mid-length (positive: nose to leeward)::

    Cn(beta) = e0 cos(beta) Cy(beta)

i.e. the centre of pressure lies e0 L ahead of mid-length at small yaw angles and moves to mid-length (the
side-area centroid) at side-on flow, behind it for flow from behind (antisymmetric about 90 deg, as for the
car). e0 = 0.15 (0.08 for the light van): assumption, argued from Hucho's car slopes [L]
(dCn/dbeta / dCy/dbeta = 0.16-0.34 wheelbase = 0.10-0.22 body length ahead of mid-wheelbase); no lorry
yaw-moment data is at hand.

Rolling moment about the ground line under the body centre (positive: top to leeward)::

    Cl(beta) = k_r Cy(beta)     (reference length = body height)

k_r is chosen so that the rolling moment about the *leeward wheel line*, which adds the lift's moment
CL (t/2)/h, is ~0.6 x Cy at the plateau: Baker's lorry rolling moment about the leeward wheel line is
0.5-0.6 x Cy [L]. For the box truck k_r = 0.52 (0.52 + 0.30 x 0.975 / 3.5 = 0.60); the implied centre of
pressure 0.52 x 3.5 = 1.82 m lies a little below the side-area centroid (~2.0 m). Coach and light van: the
same ratio of centre of pressure to side-area centroid (0.91) applied to their centroids (coach 1.93 m of
3.5 m -> 0.50; van 1.0 m of 1.96 m -> 0.47) [E].

Lift (positive: unloads the wheels), monotone cubic (PCHIP) through anchors, symmetric about 90 deg::

    b  [deg] : 0     15    30    45    60    75    90
    CL       : 0.05  0.15  0.30  0.35  0.35  0.32  0.30     (x lift_scale)

Lorry lift 0.2-0.5 at 30-60 deg [L] (Baker; Coleman & Baker 1990); the value at 0 deg and the fall
towards 90 deg are assumptions. lift_scale = 1 for the box truck and the coach, 0.5 for the light van.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
from scipy.interpolate import PchipInterpolator

from .classes import data_dir


@dataclass(frozen=True)
class CarAeroShape:
    """Parameters of the passenger car's shapes (module docstring; frontal-area basis, angles in deg).

    Parameters
    ----------
    side_slope_per_deg : float
        s0 = dCy/dbeta near 0 [1/deg] (Hucho: 0.035-0.05).
    side_linear_to_deg : float
        b_lin, the end of the linear range [deg] (Hucho: near-linear to 20-25 deg).
    side_knee_deg : float
        b_knee, the knot of the falling slope [deg].
    side_slope_at_knee_per_deg, side_slope_at_60_per_deg : float
        The slope at b_knee and at 60 deg [1/deg]; it falls linearly between the knots, to 0 at 90 deg.
    yaw_slope_per_deg : float
        sn = dCn/dbeta near 0 about mid-wheelbase [1/deg] (Hucho: 0.008-0.012).
    cp_migration_start_deg : float
        b_e, where the centre of pressure starts moving aft [deg].
    cp_migration_exponent : float
        p, the exponent of its cosine migration [-].
    roll_to_side_ratio : float
        k_l = Cl / Cy [-] (0.3-0.5 [E]).
    lift_at_0, lift_rise_at_90 : float
        CL0 and CL90 of the lift [-] [E].
    """

    side_slope_per_deg: float = 0.045
    side_linear_to_deg: float = 18.0
    side_knee_deg: float = 30.0
    side_slope_at_knee_per_deg: float = 0.020
    side_slope_at_60_per_deg: float = 0.016
    yaw_slope_per_deg: float = 0.012
    cp_migration_start_deg: float = 20.0
    cp_migration_exponent: float = 0.6
    roll_to_side_ratio: float = 0.4
    lift_at_0: float = 0.3
    lift_rise_at_90: float = 0.5


def _smoothstep(x):
    x = np.clip(x, 0.0, 1.0)
    return x * x * (3.0 - 2.0 * x)


def _table_text(header: list[str], c: dict) -> str:
    """The CSV text: the header lines, then one row per yaw angle (angle to 0.1 deg, coefficients to 1e-6)."""
    rows = [f"{b:.1f},{cy:.6f},{cn:.6f},{cl:.6f},{cz:.6f}" for b, cy, cn, cl, cz in
            zip(c["yaw_angle_deg"], c["side_force"], c["yaw_moment"], c["rolling_moment"], c["lift"])]
    return "\n".join(header + rows) + "\n"


def _integrate_slope(knots, b):
    """Integral from 0 to ``b`` (0..90 deg) of the slope piecewise linear through ``knots`` [(deg, slope)]:
    the trapezoid rule on a 0.01-deg grid that contains every knot (exact for a piecewise-linear slope)."""
    xs = np.array([k[0] for k in knots], float)
    ys = np.array([k[1] for k in knots], float)
    fine = np.linspace(0.0, 90.0, 9001)
    sl = np.interp(fine, xs, ys)
    cum = np.concatenate([[0.0], np.cumsum(0.5 * (sl[1:] + sl[:-1]) * np.diff(fine))])
    return np.interp(b, fine, cum)


def car_curves(shape: CarAeroShape, beta_deg=None) -> dict[str, np.ndarray]:
    """The passenger car's coefficient curves (module docstring) over the relative yaw angle.

    Parameters
    ----------
    shape : CarAeroShape
        The shape parameters.
    beta_deg : array of float, optional
        Relative yaw angles [deg] in [0, 180] (default 0, 1, ..., 180).

    Returns
    -------
    dict of str to ndarray
        yaw_angle_deg [deg], side_force, yaw_moment, rolling_moment, lift [-] (frontal-area basis).
    """
    b = np.arange(0.0, 181.0) if beta_deg is None else np.asarray(beta_deg, float)
    bf = np.where(b <= 90.0, b, 180.0 - b)                       # folded to 0..90
    s0 = shape.side_slope_per_deg
    knots = [(0.0, s0), (shape.side_linear_to_deg, s0), (shape.side_knee_deg, shape.side_slope_at_knee_per_deg),
             (60.0, shape.side_slope_at_60_per_deg), (90.0, 0.0)]
    cy = _integrate_slope(knots, bf)
    e0 = shape.yaw_slope_per_deg / s0
    be = shape.cp_migration_start_deg
    x = np.clip((bf - be) / (90.0 - be), 0.0, 1.0)
    e = e0 * np.clip(np.cos(np.radians(90.0 * x)), 0.0, None) ** shape.cp_migration_exponent
    cn_fold = e * cy
    cn = np.where(b <= 90.0, cn_fold, -cn_fold)
    cl = shape.roll_to_side_ratio * cy
    lift = shape.lift_at_0 + shape.lift_rise_at_90 * np.sin(np.radians(b)) ** 2
    for arr in (cy, cn, cl):
        arr[np.isclose(bf, 0.0)] = 0.0
    cn[np.isclose(b, 90.0)] = 0.0
    return {"yaw_angle_deg": b, "side_force": cy, "yaw_moment": cn + 0.0, "rolling_moment": cl, "lift": lift}


def car_csv_text(shape: CarAeroShape, note: str = "") -> str:
    """The CSV table of a car shape (1 deg steps) with a header comment naming the shape parameters.

    Parameters
    ----------
    shape : CarAeroShape
        The shape parameters.
    note : str, optional
        A second header comment line.

    Returns
    -------
    str
        The table's text.
    """
    c = car_curves(shape)
    header = ["# generated by crosswind_traci.physics.aero_shapes.write_car_csv with "
              + ", ".join(f"{k}={v}" for k, v in asdict(shape).items())]
    if note:
        header.append(f"# {note}")
    header.append("yaw_angle_deg,side_force,yaw_moment,rolling_moment,lift")
    return _table_text(header, c)


def write_car_csv(path, shape: CarAeroShape, note: str = "") -> None:
    """Write the CSV table of a car shape (:func:`car_csv_text`).

    Parameters
    ----------
    path : str or Path
        The file to write.
    shape : CarAeroShape
        The shape parameters.
    note : str, optional
        A second header comment line.
    """
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(car_csv_text(shape, note))


#: the compact car's shape: Hucho's mid-range side-force slope, the top of his yaw-moment range, and the
#: concavity beyond 18 deg calibrated with the car's driver (data/drivers/compact_car.toml) against Fig. 12;
#: and the note in its table's header
COMPACT_CAR = CarAeroShape()
COMPACT_CAR_NOTE = ("calibrated with the compact car's driver (tau = 0.92 s, perception feed-forward 0.5) "
                    "against Fig. 12 (docs/validation.md, Calibration)")


#: the generator named in the box-body tables' header line (kept as the shipped tables have it, so that
#: rewriting them changes no byte)
_BOX_BODY_GENERATOR = "crosswind_traci/data/aero/large_vehicle_curves.py"
#: lift anchors of the box-body shape (module docstring) [deg] and their coefficients
LIFT_ANCHORS_DEG = np.array([0.0, 15.0, 30.0, 45.0, 60.0, 75.0, 90.0])
LIFT_ANCHORS = np.array([0.05, 0.15, 0.30, 0.35, 0.35, 0.32, 0.30])


@dataclass(frozen=True)
class BoxBodyShape:
    """Parameters of the shapes in the module docstring (side-area basis)."""

    side_slope_per_deg: float      # s
    side_peak: float               # Cpk
    side_at_90: float              # C90
    knee_sharpness: float          # n
    cp_offset_fraction: float      # e0
    roll_to_side_ratio: float      # k_r
    lift_scale: float


BOX_BODY_SHAPES = {
    # Baker / Coleman & Baker lorry values: s mid-range 0.035 per deg, plateau 1.05 (knee 30 deg), side-on 0.95
    "box_truck": BoxBodyShape(0.035, 1.05, 0.95, 8.0, 0.15, 0.52, 1.0),
    # bus / coach: side-on 0.80 ([E] 0.7-0.9, docs/references.md); rounded edges: lower slope 0.030, knee 30 deg
    "coach": BoxBodyShape(0.030, 0.90, 0.80, 8.0, 0.15, 0.50, 1.0),
    # light van / minibus: between car and box van [E]: slope 0.025 (car ~0.020, box van 0.035 per deg on
    # the side area), plateau 0.95, side-on 0.85; centre of pressure 0.08 L ahead of mid-length; lift x 0.5
    # (a van's lift per plan area like the compact car's, ~0.12 at 30 deg, rather than a lorry's). The slope,
    # the offset and the lift were chosen inside these ranges for the driver loop's stability in side wind
    # (the van's loop is the least damped; see data/vehicles/light_van.toml).
    "light_van": BoxBodyShape(0.025, 0.95, 0.85, 8.0, 0.08, 0.47, 0.5),
}


def box_body_curves(shape: BoxBodyShape, beta_deg=None) -> dict[str, np.ndarray]:
    """A box body's coefficient curves (module docstring) over the relative yaw angle.

    Parameters
    ----------
    shape : BoxBodyShape
        The shape parameters.
    beta_deg : array of float, optional
        Relative yaw angles [deg] in [0, 180] (default 0, 1, ..., 180).

    Returns
    -------
    dict of str to ndarray
        yaw_angle_deg [deg], side_force, yaw_moment, rolling_moment, lift [-] (side-area basis).
    """
    beta = np.arange(0.0, 181.0) if beta_deg is None else np.asarray(beta_deg, float)
    b = np.minimum(beta, 180.0 - beta)
    s, cpk, n = shape.side_slope_per_deg, shape.side_peak, shape.knee_sharpness
    knee = cpk / s
    with np.errstate(divide="ignore"):
        rise = np.where(b > 0.0, ((s * b) ** -n + cpk ** -n) ** (-1.0 / n), 0.0)
    cy = rise - (cpk - shape.side_at_90) * _smoothstep((b - knee) / (90.0 - knee))
    cy = np.where(b > 0.0, cy, 0.0)
    cn = shape.cp_offset_fraction * np.cos(np.radians(beta)) * cy + 0.0   # + 0.0: no negative zeros
    cl = shape.roll_to_side_ratio * cy
    lift = shape.lift_scale * PchipInterpolator(LIFT_ANCHORS_DEG, LIFT_ANCHORS)(b)
    cn[np.isclose(beta, 90.0)] = 0.0
    return {"yaw_angle_deg": beta, "side_force": cy, "yaw_moment": cn, "rolling_moment": cl, "lift": lift}


def box_body_csv_text(name: str) -> str:
    """The CSV table of a box-body curve set (1 deg steps) with a header naming the shape parameters.

    Parameters
    ----------
    name : str
        A key of :data:`BOX_BODY_SHAPES`.

    Returns
    -------
    str
        The table's text.
    """
    shape = BOX_BODY_SHAPES[name]
    c = box_body_curves(shape)
    lines = [f"# generated by {_BOX_BODY_GENERATOR} ({name}) with "
             + ", ".join(f"{k}={v}" for k, v in asdict(shape).items()),
             "# side-area basis; yaw moment about mid-length, rolling moment about the ground line; see the TOML",
             "yaw_angle_deg,side_force,yaw_moment,rolling_moment,lift"]
    return _table_text(lines, c)


def csv_text(name: str) -> str:
    """The CSV table this module writes for a curve set.

    Parameters
    ----------
    name : str
        One of :func:`curve_set_names` (``compact_car`` or a box body).

    Returns
    -------
    str
        The table's text.
    """
    if name == "compact_car":
        return car_csv_text(COMPACT_CAR, COMPACT_CAR_NOTE)
    return box_body_csv_text(name)


def curve_set_names() -> tuple[str, ...]:
    """The curve sets whose tables this module writes."""
    return ("compact_car",) + tuple(BOX_BODY_SHAPES)


def write_all(folder=None) -> list[Path]:
    """Write every table (:func:`csv_text`) into a folder.

    Parameters
    ----------
    folder : str or Path, optional
        The folder (default: the shipped ``data/aero``).

    Returns
    -------
    list of Path
        The files written.
    """
    folder = data_dir() / "aero" if folder is None else Path(folder)
    out = []
    for name in curve_set_names():
        path = folder / f"{name}.csv"
        path.write_text(csv_text(name), encoding="utf-8")
        out.append(path)
    return out


if __name__ == "__main__":  # pragma: no cover
    for p in write_all():
        print(p)
