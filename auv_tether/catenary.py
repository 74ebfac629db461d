"""Static 3D elastic catenary of a tether between a fixed anchor and the vehicle.

Conventions (paper 001 section 3.2, cable model of Sørensen 2012 pp. 222-224)
---------------------------------------------------------------------------------
* Points in NED metres (z down). The anchor is the launch point at ``s = 0``,
  the vehicle end is at ``s = L``; ``s`` is the *unstretched* arc length.
* ``T(s)`` is the internal tension vector: the force that the part of the cable
  beyond ``s`` exerts on the part before ``s``. It points along the tangent
  ``dr/ds`` (a cable carries no compression).
* Equilibrium of an element loaded by ``q`` per unstretched metre (wet weight
  ``w`` along +z, plus optional current drag)::

      dT/ds = -q(s),        dr/ds = T/|T| (1 + |T|/EA)    (Sørensen 2012, pp. 222-224)

  with ``r(0) = anchor`` and ``r(L) = end``: six first-order equations, six
  boundary conditions. Without current ``q = w e_z`` is constant and the
  solution is the closed-form elastic catenary (Irvine 1981, eq. 2.8).
* The force the cable exerts on the anchor is ``+T(0)``; on the vehicle it is
  ``-T(L)`` (it pulls the vehicle back along the cable).

Reading of the paper's quote
----------------------------
``cable3dbvp([10 10 50], 50)`` returns the bvp4c unknown parameter ``F``, the
tension at ``s = L`` of a cable whose load is ``W = [0 0 -1]`` N/m in a *z-up*
frame: the end point lies 50 m *above* the anchor and ``F`` is the force that
holds that upper end. Seen from an ROV 50 m below the launch point (NED
``[10, 10, 50]``) the upper end is the launch point, so the quoted vector is the
force on the anchor, ``force_on_anchor``, with ``w = 1.0`` N/m (the routine's
unit load, not the 1.1 N/m of the text). See ``docs/tether.md``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.integrate import solve_bvp
from scipy.optimize import least_squares

FloatArray = NDArray[np.float64]

#: Paper 001 section 3.2: 50 m polyurethane tether. ``wet_weight`` is the text's
#: "approximately 1.1 N/m"; drag values are not in the paper (typical cable values).
TETHER_DEFAULTS: dict[str, float] = {
    "length": 50.0,  # m, unstretched
    "wet_weight": 1.1,  # N/m, submerged weight per unstretched metre
    "diameter": 0.0177,  # m
    "youngs_modulus": 0.025e9,  # Pa, polyurethane elastomer
    "normal_drag_coefficient": 1.2,  # -, cross-flow drag of a cylinder (not in the paper)
    "tangential_drag_coefficient": 0.0,  # -, skin friction along the cable (neglected)
    "water_density": 1025.0,  # kg/m^3
}


class TetherInputError(ValueError):
    """Invalid tether geometry or cable parameter; the message names the argument."""


class TetherSolveError(RuntimeError):
    """The catenary boundary value problem did not converge."""


def axial_stiffness(youngs_modulus: float, diameter: float) -> float:
    """Axial stiffness ``EA = E pi d^2 / 4`` [N] of a solid round cable."""
    if not (np.isfinite(youngs_modulus) and youngs_modulus > 0):
        raise TetherInputError(f"youngs_modulus must be finite and > 0, got {youngs_modulus!r}")
    if not (np.isfinite(diameter) and diameter > 0):
        raise TetherInputError(f"diameter must be finite and > 0, got {diameter!r}")
    return float(youngs_modulus * np.pi * diameter**2 / 4.0)


@dataclass(frozen=True)
class CableDrag:
    """Morison drag of a cable in a uniform current, per stretched metre.

    ``f = 1/2 rho d (Cn |v_n| v_n + Ct |v_t| v_t)`` with ``v_n``, ``v_t`` the current
    components normal and tangential to the cable (Sørensen 2012, cable loads).
    """

    diameter: float = TETHER_DEFAULTS["diameter"]
    normal_coefficient: float = TETHER_DEFAULTS["normal_drag_coefficient"]
    tangential_coefficient: float = TETHER_DEFAULTS["tangential_drag_coefficient"]
    water_density: float = TETHER_DEFAULTS["water_density"]

    def __post_init__(self) -> None:
        for name in ("diameter", "water_density"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise TetherInputError(f"drag.{name} must be finite and > 0, got {value!r}")
        for name in ("normal_coefficient", "tangential_coefficient"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value >= 0):
                raise TetherInputError(f"drag.{name} must be finite and >= 0, got {value!r}")


@dataclass(frozen=True)
class TetherSolution:
    """Static tether solution; all vectors NED, forces in N, lengths in m."""

    force_on_vehicle: FloatArray  # (3,) force of the cable on the vehicle, -T(L)
    force_on_anchor: FloatArray  # (3,) force of the cable on the anchor, +T(0)
    shape: FloatArray  # (k, 3) cable points r(s_i) from anchor to vehicle
    arc_length: FloatArray  # (k,) unstretched arc length s_i of the shape points
    taut: bool  # chord >= unstretched length: the cable must stretch to reach
    stretched_length: float  # m, length of the loaded cable
    max_tension: float  # N, largest |T(s)| along the cable
    method: str  # "closed_form" or "bvp"
    details: dict = field(default_factory=dict)


def _point(value: ArrayLike, name: str) -> FloatArray:
    arr = np.array(value, dtype=float).reshape(-1)
    if arr.shape != (3,):
        raise TetherInputError(f"{name} must have 3 components (NED, m), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise TetherInputError(f"{name} must be finite, got {arr.tolist()}")
    return arr


def _positive(value: float, name: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError) as exc:
        raise TetherInputError(f"{name} must be a number, got {value!r}") from exc
    if not (np.isfinite(v) and v > 0):
        raise TetherInputError(f"{name} must be finite and > 0, got {value!r}")
    return v


# --------------------------------------------------------------------------- closed form


def _closed_form_end(h: float, v0: float, w: float, length: float, ea: float, s: FloatArray):
    """Horizontal and vertical position of r(s) - r(0) for anchor tension (h, v0)."""
    vs = v0 - w * s
    if h > 0.0:
        x = h / w * (np.arcsinh(v0 / h) - np.arcsinh(vs / h)) + h * s / ea
    else:
        x = np.zeros_like(vs)
    z = (np.hypot(h, v0) - np.hypot(h, vs)) / w + (v0 * s - 0.5 * w * s**2) / ea
    return x, z


def _closed_form_residual(p: FloatArray, rho: float, dz: float, w: float, length: float,
                          ea: float) -> tuple[FloatArray, FloatArray]:
    h, v0 = p
    vl = v0 - w * length
    n0, nl = np.hypot(h, v0), np.hypot(h, vl)
    if h > 0.0:
        a0, al = np.arcsinh(v0 / h), np.arcsinh(vl / h)
    else:
        a0 = al = 0.0
    x = h / w * (a0 - al) + h * length / ea
    z = (n0 - nl) / w + (v0 * length - 0.5 * w * length**2) / ea
    inv0 = 1.0 / n0 if n0 > 0 else 0.0
    invl = 1.0 / nl if nl > 0 else 0.0
    dx_dh = (a0 - al) / w - (v0 * inv0 - vl * invl) / w + length / ea
    dx_dv = h / w * (inv0 - invl)
    dz_dv = (v0 * inv0 - vl * invl) / w + length / ea
    res = np.array([x - rho, z - dz])
    jac = np.array([[dx_dh, dx_dv], [dx_dv, dz_dv]])
    return res, jac


def _initial_guess(rho: float, dz: float, w: float, length: float, ea: float) -> FloatArray:
    """Anchor tension guess (Peyrot & Goulois 1979, as used in NREL MAP/FAST)."""
    chord = np.hypot(rho, dz)
    if chord >= length:
        t_line = ea * (chord / length - 1.0) + 0.5 * w * length
        return np.array([t_line * rho / chord, t_line * dz / chord + 0.5 * w * length])
    if rho <= 1e-9 * length:
        return np.array([0.0, 0.5 * w * (length + dz)])
    lam = np.sqrt(3.0 * ((length**2 - dz**2) / rho**2 - 1.0)) if rho > 0 else 1e6
    lam = max(lam, 0.2)
    return np.array([w * rho / (2.0 * lam), 0.5 * w * (length + dz / np.tanh(lam))])


def _solve_closed_form_tension(rho: float, dz: float, w: float, length: float, ea: float,
                               tol: float = 1e-10) -> FloatArray:
    """Anchor tension (horizontal H >= 0, vertical V0) of the elastic catenary.

    Newton iteration on Irvine's closed form (eq. 2.8) with a backtracking line
    search; a bounded least-squares solve takes over if Newton stalls.
    """
    scale = max(length, 1.0)
    p = _initial_guess(rho, dz, w, length, ea)
    vertical = rho <= 1e-12 * scale
    if vertical:
        p[0] = 0.0
    res, jac = _closed_form_residual(p, rho, dz, w, length, ea)
    for _ in range(100):
        err = float(np.max(np.abs(res)))
        if err < tol * scale:
            return p
        if vertical:
            step = np.array([0.0, -res[1] / jac[1, 1]])
        else:
            try:
                step = -np.linalg.solve(jac, res)
            except np.linalg.LinAlgError:
                break
        alpha = 1.0
        for _ in range(30):
            trial = p + alpha * step
            if not vertical:
                trial[0] = max(trial[0], 0.1 * p[0], 1e-12 * w * length)
            res_t, jac_t = _closed_form_residual(trial, rho, dz, w, length, ea)
            if np.max(np.abs(res_t)) < err:
                break
            alpha *= 0.5
        else:
            break
        p, res, jac = trial, res_t, jac_t
    # Fallback: bounded least squares on (H, V0).
    def fun(q: FloatArray) -> FloatArray:
        return _closed_form_residual(q, rho, dz, w, length, ea)[0]

    def jacf(q: FloatArray) -> FloatArray:
        return _closed_form_residual(q, rho, dz, w, length, ea)[1]

    guess = _initial_guess(rho, dz, w, length, ea)
    guess[0] = max(guess[0], 1e-9 * w * length)
    sol = least_squares(fun, guess, jac=jacf, bounds=([0.0, -np.inf], [np.inf, np.inf]),
                        xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=2000)
    if np.max(np.abs(sol.fun)) > 1e-6 * scale:
        raise TetherSolveError(
            f"closed-form catenary did not converge (horizontal distance {rho:.4g} m, "
            f"vertical {dz:.4g} m, residual {np.max(np.abs(sol.fun)):.3g} m)")
    return sol.x


def _geometry(anchor: FloatArray, end: FloatArray) -> tuple[float, float, FloatArray]:
    delta = end - anchor
    rho = float(np.hypot(delta[0], delta[1]))
    e_h = delta[:2] / rho if rho > 0 else np.array([1.0, 0.0])
    return rho, float(delta[2]), e_h


def closed_form(anchor_ned: ArrayLike, end_ned: ArrayLike, length: float, wet_weight: float,
                EA: float, *, points: int = 51) -> TetherSolution:  # noqa: N803
    """Elastic catenary in still water, closed form (Irvine 1981, eq. 2.8).

    Parameters
    ----------
    anchor_ned, end_ned : (3,) NED points [m] of the anchor (s = 0) and the vehicle end.
    length : unstretched length L [m].
    wet_weight : submerged weight w per unstretched metre [N/m], acting along +z (down).
    EA : axial stiffness [N].
    points : number of shape points.

    Returns
    -------
    TetherSolution with ``method = "closed_form"``.

    Notes
    -----
    With ``T(0) = H e_h + V0 e_z`` and ``V(s) = V0 - w s``::

        x_h(s) = H/w [asinh(V0/H) - asinh(V(s)/H)] + H s / EA
        z(s)   = [sqrt(H^2 + V0^2) - sqrt(H^2 + V(s)^2)] / w + (V0 s - w s^2 / 2) / EA

    A vertical cable (``H = 0``) that is slack hangs folded (``V`` changes sign).
    """
    anchor, end, length, w, ea = _validate(anchor_ned, end_ned, length, wet_weight, EA)
    rho, dz, e_h = _geometry(anchor, end)
    h, v0 = _solve_closed_form_tension(rho, dz, w, length, ea)
    return _closed_form_solution(anchor, end, h, v0, e_h, w, length, ea, points)


def _closed_form_solution(anchor, end, h, v0, e_h, w, length, ea, points) -> TetherSolution:
    s = np.linspace(0.0, length, max(int(points), 2))
    x, z = _closed_form_end(h, v0, w, length, ea, s)
    shape = np.column_stack([anchor[0] + e_h[0] * x, anchor[1] + e_h[1] * x, anchor[2] + z])
    shape[-1] = end
    t0 = np.array([h * e_h[0], h * e_h[1], v0])
    tl = t0 - np.array([0.0, 0.0, w * length])
    max_tension = float(max(np.hypot(h, v0), np.hypot(h, v0 - w * length)))
    # Stretched length: integral of (1 + |T|/EA) ds, closed form of int sqrt(H^2 + V^2) ds.
    def _prim(v: float) -> float:
        n = np.hypot(h, v)
        return 0.5 * (v * n + h**2 * np.arcsinh(v / h)) if h > 0 else 0.5 * v * abs(v)

    stretched = length + (_prim(v0) - _prim(v0 - w * length)) / (w * ea)
    chord = float(np.linalg.norm(end - anchor))
    return TetherSolution(
        force_on_vehicle=-tl, force_on_anchor=t0, shape=shape, arc_length=s,
        taut=bool(chord >= length), stretched_length=float(stretched),
        max_tension=max_tension, method="closed_form",
        details={"horizontal_tension": float(h), "vertical_tension_anchor": float(v0)},
    )


# --------------------------------------------------------------------------- BVP


def _validate(anchor_ned, end_ned, length, wet_weight, ea):
    anchor = _point(anchor_ned, "anchor_ned")
    end = _point(end_ned, "end_ned")
    length = _positive(length, "length")
    w = _positive(wet_weight, "wet_weight")
    ea = _positive(ea, "EA")
    if np.linalg.norm(end - anchor) < 1e-9 * length:
        raise TetherInputError(
            f"end_ned {end.tolist()} coincides with anchor_ned {anchor.tolist()}: "
            "the tether direction is undefined")
    return anchor, end, length, w, ea


def _drag_load(tension: FloatArray, strain: FloatArray, current: FloatArray,
               drag: CableDrag) -> FloatArray:
    """Drag per unstretched metre, columns of ``tension`` (3, m); still cable."""
    norm = np.linalg.norm(tension, axis=0)
    t = tension / np.maximum(norm, 1e-12)
    c = current.reshape(3, 1)
    vt = np.sum(c * t, axis=0) * t
    vn = c - vt
    k = 0.5 * drag.water_density * drag.diameter * (1.0 + strain)
    return k * (drag.normal_coefficient * np.linalg.norm(vn, axis=0) * vn
                + drag.tangential_coefficient * np.linalg.norm(vt, axis=0) * vt)


def boundary_value_solution(anchor_ned: ArrayLike, end_ned: ArrayLike, length: float,
                            wet_weight: float, EA: float,  # noqa: N803
                            current_ned: ArrayLike | None = None, *,
                            drag: CableDrag | None = None, tol: float = 1e-6,
                            points: int = 51) -> TetherSolution:
    """Solve the 3D cable equations with ``scipy.integrate.solve_bvp``.

    Parameters
    ----------
    anchor_ned, end_ned, length, wet_weight, EA : as in :func:`solve`.
    current_ned : (3,) uniform current [m/s] NED, or None for still water.
    drag : drag model; default :class:`CableDrag` with the paper's diameter.
    tol : solve_bvp residual tolerance (on the normalised equations).
    points : number of shape points.

    Notes
    -----
    States ``y = [r/L, T/F]`` over ``u = s/L`` with ``F = wL``::

        d(r/L)/du = t (1 + |T|/EA),      d(T/F)/du = -(w e_z + f_drag(t)) / w

    with ``t = T/|T|``; boundary conditions ``r(0) = anchor``, ``r(L) = end``.
    The closed-form still-water catenary is the initial guess; if that fails,
    continuation in the current speed (25, 50, 75, 100 %).
    """
    anchor, end, length, w, ea = _validate(anchor_ned, end_ned, length, wet_weight, EA)
    current = np.zeros(3) if current_ned is None else _point(current_ned, "current_ned")
    drag = CableDrag() if drag is None else drag
    scale_f = w * length
    guess = closed_form(anchor, end, length, w, ea, points=41)
    u = guess.arc_length / length
    t0 = guess.force_on_anchor
    tension_guess = (t0[:, None] - np.outer([0.0, 0.0, w], guess.arc_length)) / scale_f
    y0 = np.vstack([(guess.shape - anchor).T / length, tension_guess])
    e_z = np.array([0.0, 0.0, 1.0]).reshape(3, 1)
    use_drag = bool(np.any(current != 0.0))
    v_anchor = t0[2]
    if (not use_drag and guess.details["horizontal_tension"] == 0.0
            and v_anchor * (v_anchor - w * length) <= 0.0):
        # Vertical slack cable in still water: it hangs folded, |T| = 0 at the fold and
        # the tangent is undefined there; the closed form is the exact (limit) solution.
        guess.details["reason"] = "vertical slack cable hangs folded; BVP singular"
        return guess

    def fun(uu: FloatArray, y: FloatArray) -> FloatArray:
        tension = y[3:] * scale_f
        # Smooth floor on |T| (1e-4 wL): keeps the tangent defined through a near fold.
        norm = np.sqrt(np.sum(tension**2, axis=0) + (1e-4 * scale_f) ** 2)
        strain = norm / ea
        dr = tension / norm * (1.0 + strain)
        load = w * e_z * np.ones_like(uu)
        if use_drag:
            load = load + _drag_load(tension, strain, continuation["factor"] * current, drag)
        return np.vstack([dr, -load * length / scale_f])

    target = (end - anchor) / length

    def bc(ya: FloatArray, yb: FloatArray) -> FloatArray:
        return np.concatenate([ya[:3], yb[:3] - target])

    continuation = {"factor": 1.0}
    sol = solve_bvp(fun, bc, u, y0, tol=tol, max_nodes=5000)
    if not sol.success and use_drag:
        # Continuation in the current speed, each step starting from the previous shape.
        mesh, guess_y = u, y0
        for factor in (0.25, 0.5, 0.75, 1.0):
            continuation["factor"] = factor
            sol = solve_bvp(fun, bc, mesh, guess_y, tol=tol, max_nodes=20000)
            if not sol.success:
                break
            mesh, guess_y = sol.x, sol.y
    if not sol.success and not use_drag:
        guess.details["reason"] = f"solve_bvp: {sol.message}; closed form is exact in still water"
        return guess
    if not sol.success:
        raise TetherSolveError(f"solve_bvp did not converge: {sol.message} "
                               f"(anchor {anchor.tolist()}, end {end.tolist()})")
    s = np.linspace(0.0, 1.0, max(int(points), 2))
    y = sol.sol(s)
    shape = anchor + y[:3].T * length
    shape[0], shape[-1] = anchor, end
    tension = y[3:] * scale_f
    t_anchor, t_end = sol.y[3:, 0] * scale_f, sol.y[3:, -1] * scale_f
    norms = np.linalg.norm(sol.y[3:], axis=0) * scale_f
    dense = np.linspace(0.0, 1.0, 401)
    stretch = np.trapezoid(1.0 + np.linalg.norm(sol.sol(dense)[3:], axis=0) * scale_f / ea,
                           dense) * length
    chord = float(np.linalg.norm(end - anchor))
    return TetherSolution(
        force_on_vehicle=-t_end, force_on_anchor=t_anchor, shape=shape, arc_length=s * length,
        taut=bool(chord >= length), stretched_length=float(stretch),
        max_tension=float(np.max(norms)), method="bvp",
        details={"tension": tension.T, "nodes": int(sol.x.size),
                 "rms_residual": float(np.max(sol.rms_residuals))},
    )


def solve(anchor_ned: ArrayLike, end_ned: ArrayLike, length: float, wet_weight: float,
          EA: float, current_ned: ArrayLike | None = None, *,  # noqa: N803
          drag: CableDrag | None = None, method: str = "auto",
          points: int = 51) -> TetherSolution:
    """Static tether between the anchor and the vehicle: end forces and shape.

    Parameters
    ----------
    anchor_ned : (3,) anchor (launch point) NED [m], ``s = 0``.
    end_ned : (3,) vehicle attachment point NED [m], ``s = L``.
    length : unstretched length L [m] (paper 001: 50 m).
    wet_weight : submerged weight per unstretched metre [N/m], along +z (down).
    EA : axial stiffness [N], see :func:`axial_stiffness` (paper 001: 6.15 kN).
    current_ned : (3,) uniform current [m/s], optional; needs the BVP.
    drag : :class:`CableDrag` used with a current.
    method : ``"auto"`` (closed form in still water, BVP with a current),
        ``"closed_form"`` or ``"bvp"``.
    points : number of shape points.

    Returns
    -------
    TetherSolution
        ``force_on_vehicle = -T(L)``: the cable pulls the vehicle back along its
        end tangent. ``force_on_anchor = +T(0)``. The paper's quoted
        ``[46.43, 46.49, 257.67]`` N (``cable3dbvp``, z up) is, for a vehicle 50 m
        below the anchor, ``force_on_anchor`` with ``w = 1.0`` N/m.

    Raises
    ------
    TetherInputError : non-finite or wrongly sized point, non-positive length,
        weight or stiffness, end point equal to the anchor, unknown method.
    TetherSolveError : no convergence.
    """
    still = current_ned is None or not np.any(np.asarray(current_ned, dtype=float) != 0.0)
    if method == "auto":
        method = "closed_form" if still else "bvp"
    if method == "closed_form":
        if not still:
            raise TetherInputError("method='closed_form' cannot take a current_ned; use 'bvp'")
        return closed_form(anchor_ned, end_ned, length, wet_weight, EA, points=points)
    if method == "bvp":
        return boundary_value_solution(anchor_ned, end_ned, length, wet_weight, EA, current_ned,
                                       drag=drag, points=points)
    raise TetherInputError(f"method must be 'auto', 'closed_form' or 'bvp', got {method!r}")


def end_force_closed_form(relative_end: ArrayLike, length: float, wet_weight: float,
                          EA: float) -> FloatArray:  # noqa: N803
    """Force on the vehicle [N] for many relative end points (n, 3), still water.

    The batch form used to generate training samples; same convention as
    :func:`solve` (``-T(L)``).
    """
    pts = np.atleast_2d(np.asarray(relative_end, dtype=float))
    if pts.ndim != 2 or pts.shape[1] != 3:
        raise TetherInputError(f"relative_end must have shape (n, 3), got {pts.shape}")
    length = _positive(length, "length")
    w = _positive(wet_weight, "wet_weight")
    ea = _positive(EA, "EA")
    out = np.empty_like(pts)
    for i, p in enumerate(pts):
        if not np.all(np.isfinite(p)) or np.linalg.norm(p) < 1e-9 * length:
            raise TetherInputError(f"relative_end[{i}] = {p.tolist()} is not a valid end point")
        rho, dz, e_h = _geometry(np.zeros(3), p)
        h, v0 = _solve_closed_form_tension(rho, dz, w, length, ea)
        out[i] = [-h * e_h[0], -h * e_h[1], -(v0 - w * length)]
    return out
