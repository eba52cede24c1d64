"""Target spectra, length scales and coherence of the along-wind turbulence.

All functions are pure and vectorised over numpy arrays; SI units (m, s, Hz, m/s).

References
----------
IEC 61400-1 (2005), Annex B: Kaimal spectrum, longitudinal scale parameter Lambda_1 = 0.7 z (z < 60 m),
42 m above, integral length L_u = 8.1 Lambda_1 [S] (docs/references.md, "Wind").
IEC 61400-1 (1999, ed. 2): von Karman model with L = 3.5 Lambda_1 [L] (as commonly quoted; not
checked against the standard here).
Davenport, A. G. (1961), Q. J. R. Meteorol. Soc. 87, 194-211: coherence exp(-C f dx / U), C ~ 7-10 [L].
"""
from __future__ import annotations

import numpy as np

from ..errors import ConfigError
from .profile import minimum_height_m, roughness_factor

#: spectrum names accepted by :func:`target_spectrum` and ``synthesise_turbulence``
SPECTRA = ("kaimal", "von_karman")

#: Davenport decay coefficient for separations along the road (across the wind for a crosswind).
#: Assumption: the upper end of the range C ~ 7-10 (docs/references.md, "Wind"), because the road is mostly
#: crossed by the wind, so separations along it are lateral ones, for which the decay is the fastest.
DAVENPORT_DECAY = 10.0


def iec_scale_parameter_m(height_m):
    """Longitudinal turbulence scale parameter Lambda_1 at a height.

    Parameters
    ----------
    height_m : float or array
        Height above the ground z [m].

    Returns
    -------
    float or array
        Lambda_1 [m]: 0.7 z for z <= 60 m, 42 m above.

    References
    ----------
    IEC 61400-1 (2005), Eq. (5).
    """
    z = np.asarray(height_m, float)
    return np.where(z <= 60.0, 0.7 * z, 42.0)  # IEC 61400-1 (5)


def default_length_scale_m(height_m, spectrum: str = "kaimal"):
    """Integral length scale of the along-wind component for a spectrum at a height.

    Parameters
    ----------
    height_m : float or array
        Height above the ground z [m].
    spectrum : {"kaimal", "von_karman"}, optional
        The spectrum the scale belongs to.

    Returns
    -------
    float or array
        L [m]: Kaimal L_u = 8.1 Lambda_1 (56.7 m at 10 m); von Karman L = 3.5 Lambda_1
        (:func:`iec_scale_parameter_m`).

    References
    ----------
    IEC 61400-1 (2005), Table B.1 (Kaimal); IEC 61400-1 (1999), ed. 2, isotropic model (von Karman) [L].
    """
    spectrum = check_spectrum(spectrum)
    factor = 8.1 if spectrum == "kaimal" else 3.5
    return factor * iec_scale_parameter_m(height_m)


#: EN 1991-1-4 Annex B's reference length scale L_t [m] and reference height z_t [m], Eq. (B.1)
EN1991_REFERENCE_LENGTH_M = 300.0
EN1991_REFERENCE_HEIGHT_M = 200.0

#: EN 1991-1-4's spectrum (B.2), 6.8 f_L / (1 + 10.2 f_L)^(5/3) with f_L = f L / U, is the Kaimal form
#: 4 f_K / (1 + 6 f_K)^(5/3) with f_K = 1.7 f_L (6.8 / 4 = 10.2 / 6 = 1.7): the Kaimal (and integral)
#: length scale of EN's spectrum is 1.7 times its L(z)
EN1991_TO_INTEGRAL_LENGTH = 1.7


def en1991_length_scale_m(height_m, roughness_length_m, minimum_height_m: float):
    """EN 1991-1-4's turbulent length scale L(z) at heights above the ground.

    Parameters
    ----------
    height_m : float or array
        Height above the ground z [m].
    roughness_length_m : float
        Terrain roughness length z0 [m].
    minimum_height_m : float
        The terrain's z_min [m] (EN 1991-1-4 Table 4.1; :func:`.profile.minimum_height_m`): below it
        L(z) = L(z_min).

    Returns
    -------
    float or array
        L(z) [m] of EN's spectrum (B.2); the Kaimal length scale of the same spectrum is
        :data:`EN1991_TO_INTEGRAL_LENGTH` times it (:func:`integral_length_scale_m`).

    Notes
    -----
    L(z) = L_t (z / z_t)^alpha with alpha = 0.67 + 0.05 ln z0 (z0 in m), L_t = 300 m, z_t = 200 m. Over
    z0 = 0.3 m terrain: 31.6 m below z_min = 5 m, 48 m at 10 m, 131 m at 51.5 m (a bridge deck).

    References
    ----------
    EN 1991-1-4 (2005), Annex B, Eq. (B.1).
    """
    alpha = 0.67 + 0.05 * np.log(float(roughness_length_m))  # EN 1991-1-4 (B.1)
    z = np.maximum(np.asarray(height_m, float), float(minimum_height_m))
    return EN1991_REFERENCE_LENGTH_M * (z / EN1991_REFERENCE_HEIGHT_M) ** alpha  # (B.1)


def integral_length_scale_m(height_m, roughness_length_m, minimum_height_m: float):
    """The Kaimal / von Karman length scale that reproduces EN 1991-1-4's spectrum at a height.

    Parameters
    ----------
    height_m : float or array
        Height above the ground z [m].
    roughness_length_m : float
        Terrain roughness length z0 [m].
    minimum_height_m : float
        The terrain's z_min [m].

    Returns
    -------
    float or array
        1.7 L(z) [m] (:func:`en1991_length_scale_m`): 53.8 m at grade and 223 m on a 51.5 m deck over
        z0 = 0.3 m terrain (IEC 61400-1's Kaimal scale at 10 m is 56.7 m).

    Notes
    -----
    The Kaimal spectrum with this length scale is EN 1991-1-4's spectrum (B.2) exactly: both are
    4 sigma^2 (L/U) / (1 + 6 f L/U)^(5/3) with L = 1.7 L(z). Its integral time scale is L / U.

    References
    ----------
    EN 1991-1-4 (2005), Annex B, Eqs. (B.1)-(B.2).
    """
    return EN1991_TO_INTEGRAL_LENGTH * en1991_length_scale_m(height_m, roughness_length_m, minimum_height_m)


#: height above the road at which the turbulence's length and time scales are taken [m]. Assumption: the
#: mid-height of the tallest vehicles; below the terrain's z_min (5 m over z0 = 0.3 m) EN 1991-1-4 takes
#: L(z_min), so at grade it does not matter, and on a 50 m deck 2 m move L by 2 %
VEHICLE_REFERENCE_HEIGHT_M = 2.0


def station_time_scales(heights_m, roughness_length_m, u10_mps, length_scale_m=None, turbulence_height_m=10.0):
    """Length scale and mean speed of the turbulence spectrum at stations along the road.

    Parameters
    ----------
    heights_m : array
        Height above the ground of each station's traffic [m] (road height + the vehicles' reference
        height :data:`VEHICLE_REFERENCE_HEIGHT_M`).
    roughness_length_m : float
        Terrain roughness length z0 [m].
    u10_mps : float
        U10 [m/s] (the run's mean).
    length_scale_m : float, optional
        One length scale for every station [m], its mean speed taken at ``turbulence_height_m`` over
        flat terrain. Default: EN 1991-1-4 Annex B at each station's height
        (:func:`integral_length_scale_m`) with the mean wind c_r(z) U10 there.
    turbulence_height_m : float, optional
        Height of a given ``length_scale_m``'s mean speed [m].

    Returns
    -------
    (array, array)
        Length scale L [m] and mean speed U [m/s] per station: the spectrum's time scale is L / U (over
        z0 = 0.3 m terrain, L = 54 m at grade and 223 m on a 51.5 m deck).

    References
    ----------
    EN 1991-1-4 (2005), Eqs. (4.3)-(4.4) and Annex B, (B.1)-(B.2).
    """
    z = np.asarray(heights_m, float)
    z0 = float(roughness_length_m)
    if length_scale_m is None:
        return integral_length_scale_m(z, z0, minimum_height_m(z0)), u10_mps * roughness_factor(z, z0)
    speed = u10_mps * float(roughness_factor(turbulence_height_m, z0))
    return np.full(z.shape, float(length_scale_m)), np.full(z.shape, speed)


def check_spectrum(spectrum: str) -> str:
    """The spectrum's canonical name (``"kaimal"`` or ``"von_karman"``; case, dashes and spaces ignored).

    Parameters
    ----------
    spectrum : str
        The name given.

    Raises
    ------
    ConfigError
        Not one of :data:`SPECTRA`.
    """
    name = str(spectrum).lower().replace("-", "_").replace(" ", "_")
    if name == "vonkarman":
        name = "von_karman"
    if name not in SPECTRA:
        raise ConfigError("spectrum", spectrum, " or ".join(SPECTRA))
    return name


def kaimal_spectrum(frequency_hz, sigma_mps, length_scale_m, mean_speed_mps):
    """One-sided Kaimal spectrum of the along-wind component.

    Parameters
    ----------
    frequency_hz : float or array
        Frequency f [Hz] (its magnitude is used).
    sigma_mps : float or array
        Standard deviation sigma [m/s].
    length_scale_m : float or array
        Integral length scale L [m].
    mean_speed_mps : float or array
        Mean wind speed U [m/s].

    Returns
    -------
    float or array
        S(f) [m^2/s^2 per Hz].

    Notes
    -----
    S(f) = 4 sigma^2 (L/U) / (1 + 6 f L / U)^(5/3). Its integral over 0 <= f < inf is sigma^2; its
    inertial range falls as f^(-5/3).

    References
    ----------
    IEC 61400-1 (2005), Eq. (B.14).
    """
    f = np.abs(np.asarray(frequency_hz, float))
    time_scale = np.asarray(length_scale_m, float) / np.asarray(mean_speed_mps, float)
    return 4.0 * np.square(sigma_mps) * time_scale / (1.0 + 6.0 * f * time_scale) ** (5.0 / 3.0)  # IEC 61400-1 (B.14)


def von_karman_spectrum(frequency_hz, sigma_mps, length_scale_m, mean_speed_mps):
    """One-sided von Karman spectrum of the along-wind component.

    Parameters
    ----------
    frequency_hz : float or array
        Frequency f [Hz] (its magnitude is used).
    sigma_mps : float or array
        Standard deviation sigma [m/s].
    length_scale_m : float or array
        Integral length scale L [m].
    mean_speed_mps : float or array
        Mean wind speed U [m/s].

    Returns
    -------
    float or array
        S(f) [m^2/s^2 per Hz].

    Notes
    -----
    S(f) = 4 sigma^2 (L/U) / (1 + 70.8 (f L / U)^2)^(5/6). Its integral is sigma^2.

    References
    ----------
    von Karman, T. (1948), as commonly quoted [L] (docs/references.md, "Wind").
    """
    f = np.abs(np.asarray(frequency_hz, float))
    time_scale = np.asarray(length_scale_m, float) / np.asarray(mean_speed_mps, float)
    return 4.0 * np.square(sigma_mps) * time_scale / (1.0 + 70.8 * (f * time_scale) ** 2) ** (5.0 / 6.0)  # von Karman


def target_spectrum(frequency_hz, sigma_mps, length_scale_m, mean_speed_mps, spectrum: str = "kaimal"):
    """The target spectrum of the synthesis: :func:`kaimal_spectrum` or :func:`von_karman_spectrum`.

    Parameters
    ----------
    frequency_hz : float or array
        Frequency f [Hz].
    sigma_mps : float or array
        Standard deviation sigma [m/s].
    length_scale_m : float or array
        Integral length scale L [m].
    mean_speed_mps : float or array
        Mean wind speed U [m/s].
    spectrum : {"kaimal", "von_karman"}, optional
        Which spectrum.

    Returns
    -------
    float or array
        S(f) [m^2/s^2 per Hz].
    """
    if check_spectrum(spectrum) == "kaimal":
        return kaimal_spectrum(frequency_hz, sigma_mps, length_scale_m, mean_speed_mps)
    return von_karman_spectrum(frequency_hz, sigma_mps, length_scale_m, mean_speed_mps)


def davenport_coherence(frequency_hz, separation_m, mean_speed_mps, decay=DAVENPORT_DECAY):
    """Root coherence of the along-wind component at two points a distance apart.

    Parameters
    ----------
    frequency_hz : float or array
        Frequency f [Hz].
    separation_m : float or array
        Separation dx [m].
    mean_speed_mps : float or array
        Mean wind speed U [m/s].
    decay : float, optional
        Decay coefficient C [-] (default :data:`DAVENPORT_DECAY` = 10).

    Returns
    -------
    float or array
        coh(f, dx) [-].

    Notes
    -----
    coh(f, dx) = exp(-C |f| |dx| / U).

    References
    ----------
    Davenport, A. G. (1961), Q. J. R. Meteorol. Soc. 87, 194-211 [L] (docs/references.md, "Wind").
    """
    f = np.abs(np.asarray(frequency_hz, float))
    dx = np.abs(np.asarray(separation_m, float))
    return np.exp(-decay * f * dx / np.asarray(mean_speed_mps, float))  # Davenport (1961)


#: Davenport decay coefficient for vertical separations (the lower end of the measured 10-16 range for the
#: along-wind component; a lower decay keeps more of the gusts, the conservative side)
VERTICAL_DECAY = 10.0


def height_admittance(frequency_hz, height_m, mean_speed_mps, decay=VERTICAL_DECAY):
    """Aerodynamic admittance of a body of a given height: the part of the along-wind spectrum left in the
    load averaged over the height, with Davenport's exponential coherence.

    Parameters
    ----------
    frequency_hz : float or array
        Frequency f [Hz].
    height_m : float
        Height the load is averaged over h [m] (> 0).
    mean_speed_mps : float
        Mean wind speed U [m/s] (> 0).
    decay : float, optional
        Vertical decay coefficient C_z [-] (default :data:`VERTICAL_DECAY`).

    Returns
    -------
    float or array
        chi^2(f) [-], 1 at f = 0, falling as 2 / eta at high frequency.

    Notes
    -----
    The variance of the average over a line of length h of a field with root coherence exp(-eta |dz| / h),
    eta = C_z f h / U: chi^2 = 2 (eta - 1 + exp(-eta)) / eta^2 (quasi-steady loads, no body-induced
    unsteadiness). Used to measure whether the vehicle's height-wise averaging matters
    (``validation.anchors.turbulence_lane_keeping``); the coupling does not apply it (docs/validation.md,
    "Aerodynamic admittance").

    References
    ----------
    Davenport, A. G. (1961), Q. J. R. Meteorol. Soc. 87, 194-211 [L]; Simiu, E. & Scanlan, R. H. (1996).
    Wind Effects on Structures, 3rd ed., Wiley, Sec. 2.3.4 [L] (docs/references.md, "Wind").
    """
    f = np.abs(np.asarray(frequency_hz, float))
    eta = decay * f * float(height_m) / float(mean_speed_mps)
    small = eta < 1e-2     # the closed form cancels there: its series, truncated below 3e-11
    safe = np.where(small, 1.0, eta)
    chi2 = 2.0 * (safe - 1.0 + np.exp(-safe)) / safe ** 2
    return np.where(small, 1.0 - eta / 3.0 + eta ** 2 / 12.0 - eta ** 3 / 60.0, chi2)
