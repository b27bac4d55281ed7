"""Parameters of the default model: segment masses, mass centres, inertias and geometry scales.

Everything is computed from the cited tables in ``data/default_model`` (see the header of each CSV):
segment inertia parameters of de Leva 1996 (J Biomech 29:1223, Table 4, males) or of Dumas, Cheze &
Verriest 2007 (J Biomech 40:543, Table 2, males and females), whole-body ratios of
Winter 2009, the hip joint centre of Bell et al. 1990, the ankle and subtalar axes of Inman 1976, the
MTP axis of Isman & Inman 1969, and the project's own anatomical construction where a CSV says so.

The geometry is held as the *reference subject* (de Leva's male mean, 1.741 m, 73 kg) plus one scale
vector per body (x, y, z): a point of a body at reference coordinates ``p_ref`` is at
``p_ref * scale[body]`` in the subject. Inertias are held as per-axis second moments of mass
``S_k = sum m x_k^2`` (principal, body axes), so scaling a body by ``(sx, sy, sz)`` maps ``S_k`` to
``S_k * s_k^2``; ``I_xx = S_y + S_z`` etc.
"""

from __future__ import annotations

import copy
import csv
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

#: Bodies of the model, in BodySet order.
BODIES = [
    "pelvis",
    "femur_r",
    "tibia_r",
    "talus_r",
    "calcn_r",
    "toes_r",
    "femur_l",
    "tibia_l",
    "talus_l",
    "calcn_l",
    "toes_l",
    "torso",
]


def _lumped(parts, pct, second_moments) -> tuple[float, np.ndarray, np.ndarray]:
    """One rigid body from segments (name, mass centre [m], length [m]): mass fraction, mass
    centre, and second moments about its mass centre per axis (each part's own,
    ``second_moments(name, fraction, length)``, plus the parallel-axis terms), all per unit body
    mass."""
    m = sum(pct(s) for s, _, _ in parts)
    c = sum(pct(s) * cc for s, cc, _ in parts) / m
    S = np.zeros(3)
    for s, cc, ln in parts:
        S += second_moments(s, pct(s), ln) + pct(s) * (cc - c) ** 2
    return m, c, S


def data_dir() -> Path:
    """The folder of the default model's tables (installed copy first, then the source tree)."""
    here = Path(__file__).resolve()
    for cand in (
        here.parents[1] / "data" / "default_model",
        here.parents[3] / "data" / "default_model",
    ):
        if (cand / "segments_deleva1996.csv").is_file():
            return cand
    raise FileNotFoundError(f"default-model tables not found beside {here}")


def read_table(name: str) -> list[dict[str, str]]:
    """Rows of a CSV table of ``data/default_model`` (``#`` lines are the citation header)."""
    with open(data_dir() / name, newline="") as f:
        lines = [ln for ln in f if not ln.startswith("#")]
    return list(csv.DictReader(lines))


def _dimensions() -> dict[str, float]:
    return {r["name"]: float(r["value"]) for r in read_table("dimensions.csv")}


#: Segment inertia tables of ``make_parameters(segment_table=...)``: de Leva 1996 (males) and
#: Dumas, Cheze & Verriest 2007 (males, females).
SEGMENT_TABLES = ("deleva1996", "dumas2007", "dumas2007_female")

#: The segment table of the default model (one of ``SEGMENT_TABLES``).
DEFAULT_SEGMENT_TABLE = "deleva1996"

#: Knee models of ``make_parameters(knee=...)``.
KNEE_MODELS = ("hinge", "fourbar")


def _segments() -> dict[str, dict[str, float]]:
    out = {}
    for r in read_table("segments_deleva1996.csv"):
        out[r["segment"]] = {
            k: float(r[k])
            for k in ("length_mm", "mass_pct", "com_pct", "r_sag_pct", "r_trans_pct", "r_long_pct")
        }
    return out


def _dumas_segments(sex: str) -> dict[str, dict[str, float]]:
    keys = ("length_mm", "mass_pct", "com_x_pct", "com_y_pct", "com_z_pct")
    keys += ("r_xx_pct", "r_yy_pct", "r_zz_pct")
    return {
        r["segment"]: {k: float(r[k]) for k in keys}
        for r in read_table("segments_dumas2007.csv")
        if r["sex"] == sex
    }


@dataclass
class DefaultModelParameters:
    """The editable parameters of one default model (SI units, radians).

    Attributes:
        height, mass: stature [m] and body mass [kg] the model was made for.
        body_mass: kg per body (``BODIES``).
        body_com: mass centre per body in its own frame at reference coordinates [m] (scaled with
            ``scale`` when written).
        body_second_moments: per-axis second moments of mass S_x, S_y, S_z [kg m^2] about the mass
            centre, in the subject (already scaled).
        scale: per-body (sx, sy, sz) geometry scale from the reference subject.
        ref: reference-subject geometry: joint locations, landmarks and dimensions [m].
        patella_radius, patella_angle0, patella_rate: the patella's path about the knee axis in the
            femur frame (reference radius [m], angle at full extension [rad], d(angle)/d(knee_angle)).
        muscle_overrides: muscle name -> {OpenSim property: value} applied when writing.
        segment_table: the segment inertia table the masses, mass centres and inertias came from
            (``SEGMENT_TABLES``).
        knee: ``"hinge"`` (rotation about a fixed axis) or ``"fourbar"`` (plus the tibia translation
            of the cruciate four-bar linkage, ``knee.knee_translation``); see ``KNEE_MODELS``.
        strength: where the maximal isometric forces come from: ``"delp1990"`` (Delp's fixed
            forces) or ``"handsfield2014"`` (``strength.handsfield_forces``); see
            ``strength.STRENGTH_MODELS``.
        specific_tension: sigma [Pa] of ``strength="handsfield2014"``.
    """

    height: float
    mass: float
    body_mass: dict[str, float]
    body_com: dict[str, np.ndarray]
    body_second_moments: dict[str, np.ndarray]
    scale: dict[str, np.ndarray]
    ref: dict[str, object]
    patella_radius: float = 0.055
    patella_angle0: float = math.radians(25.0)
    patella_rate: float = 0.7
    muscle_overrides: dict[str, dict[str, float]] = field(default_factory=dict)
    segment_table: str = "deleva1996"
    knee: str = "hinge"
    strength: str = "delp1990"
    specific_tension: float = 3.0e5  # strength.HANDSFIELD_SPECIFIC_TENSION (strength imports this)

    def copy(self) -> DefaultModelParameters:
        """A deep copy (the variation functions return modified copies)."""
        return copy.deepcopy(self)

    @property
    def total_mass(self) -> float:
        """Sum of the body masses [kg]."""
        return float(sum(self.body_mass.values()))

    def inertia(self, body: str) -> np.ndarray:
        """Principal moments (Ixx, Iyy, Izz) about the mass centre in body axes [kg m^2]."""
        s = self.body_second_moments[body]
        return np.array([s[1] + s[2], s[0] + s[2], s[0] + s[1]])

    def set_inertia(self, body: str, moments: np.ndarray) -> None:
        """Sets the principal moments (Ixx, Iyy, Izz) [kg m^2] (must satisfy the triangle inequality)."""
        ixx, iyy, izz = (float(v) for v in moments)
        s = 0.5 * np.array([iyy + izz - ixx, ixx + izz - iyy, ixx + iyy - izz])
        if np.any(s < 0):
            raise ValueError(f"{body}: moments {moments} violate the triangle inequality")
        self.body_second_moments[body] = s


def _moments_from_radii(m: float, length: float, r_sag: float, r_trans: float, r_long: float):
    """Per-axis second moments S from de Leva's radii of gyration (x: sagittal axis = AP, y:
    longitudinal, z: transverse) of a segment of mass m and length [m]; radii in % of length."""
    ixx, iyy, izz = (m * (r / 100.0 * length) ** 2 for r in (r_sag, r_long, r_trans))
    return 0.5 * np.array([iyy + izz - ixx, ixx + izz - iyy, ixx + iyy - izz])


def _reference(
    segment_table: str = "deleva1996",
) -> tuple[dict[str, object], dict[str, float], dict[str, np.ndarray], dict[str, np.ndarray]]:
    """Reference-subject geometry, body masses (fractions of body mass), mass centres and second
    moments per unit body mass. The geometry (joint centres, lengths) is the same for every
    segment table; the table sets the masses, mass centres and inertias."""
    if segment_table not in SEGMENT_TABLES:
        raise ValueError(f"segment_table must be one of {SEGMENT_TABLES}; got {segment_table!r}")
    dim = _dimensions()
    seg = _segments()
    H = dim["reference_stature"]
    ankle_h = dim["ankle_height"] * H
    # de Leva's lengths scaled so that the stacked segments (head, trunk, thigh, shank) plus the ankle
    # height equal the stature (construction: the table's lengths come from different samples).
    stack = sum(seg[s]["length_mm"] for s in ("head", "trunk", "thigh", "shank")) / 1000.0
    k = (H - ankle_h) / stack

    def L(s: str) -> float:
        return seg[s]["length_mm"] / 1000.0 * k

    thigh, shank = L("thigh"), L("shank")
    lt, mt, ut, head = L("lower_trunk"), L("middle_trunk"), L("upper_trunk"), L("head")
    foot_len = dim["foot_length"] * H
    ias = dim["inter_asis_width"] * H
    hjc_z = ias * (0.5 - dim["hjc_medial"])
    lumbar = np.array([-dim["lumbar_joint_posterior"] * lt, lt, 0.0])
    x_axis = -lumbar[0]  # trunk axis above the hip centres, in the torso frame
    heel_to_ankle = dim["ankle_from_heel"] * foot_len
    ankle_c = np.array([heel_to_ankle, ankle_h, 0.0])  # ankle centre in the calcn frame
    subtalar_c = np.array(
        [dim["subtalar_from_heel"] * foot_len, dim["subtalar_height"] * ankle_h, 0.0]
    )
    mtp_c = np.array([dim["mtp_from_heel"] * foot_len, dim["mtp_height"] * ankle_h, 0.0])

    def axis_deg(a: float) -> float:
        return math.radians(dim[a])

    fa, ta = axis_deg("ankle_axis_frontal_tilt"), axis_deg("ankle_axis_transverse_tilt")
    ankle_axis = np.array([-math.sin(ta), -math.sin(fa), 1.0])
    ankle_axis /= np.linalg.norm(ankle_axis)
    el, dv = axis_deg("subtalar_axis_elevation"), axis_deg("subtalar_axis_deviation")
    subtalar_axis = np.array(
        [math.cos(el) * math.cos(dv), math.sin(el), -math.cos(el) * math.sin(dv)]
    )
    ma = axis_deg("mtp_axis_angle")
    mtp_axis = np.array([-math.cos(ma), 0.0, math.sin(ma)])

    ref: dict[str, object] = {
        "stature": H,
        "body_mass": dim["reference_mass"],
        "thigh_length": thigh,
        "shank_length": shank,
        "foot_length": foot_len,
        "ankle_height": ankle_h,
        "foot_width": dim["foot_width"] * H,
        "inter_asis_width": ias,
        "hip_r": np.array([0.0, 0.0, hjc_z]),
        "lumbar": lumbar,
        "knee": np.array([0.0, -thigh, 0.0]),
        "ankle": np.array([0.0, -shank, 0.0]),
        "subtalar_in_talus": subtalar_c - ankle_c,
        "subtalar_in_calcn": subtalar_c,
        "mtp_in_calcn": mtp_c,
        "ankle_axis": ankle_axis,
        "subtalar_axis": subtalar_axis,
        "mtp_axis": mtp_axis,
        "contact_heel_radius": dim["contact_heel_radius"] * foot_len,
        "contact_front_radius": dim["contact_front_radius"] * foot_len,
    }

    frac: dict[str, float] = {}
    com: dict[str, np.ndarray] = {}
    S: dict[str, np.ndarray] = {}  # per kg of body mass

    def pct(s: str) -> float:
        return seg[s]["mass_pct"] / 100.0

    def radii(s: str, m: float, length: float) -> np.ndarray:
        g = seg[s]
        return _moments_from_radii(m, length, g["r_sag_pct"], g["r_trans_pct"], g["r_long_pct"])

    # Pelvis = de Leva's lower trunk (OMPH-MIDH): the lumbar joint is at the omphalion level.
    frac["pelvis"] = pct("lower_trunk")
    com["pelvis"] = np.array([0.0, lt * (1.0 - seg["lower_trunk"]["com_pct"] / 100.0), 0.0])
    S["pelvis"] = radii("lower_trunk", frac["pelvis"], lt)

    # Torso = middle + upper trunk + head + both arms hanging beside the trunk (parallel axes).
    y_xyph, y_cerv = mt, mt + ut
    parts = [
        (
            "middle_trunk",
            np.array([x_axis, y_xyph - seg["middle_trunk"]["com_pct"] / 100 * mt, 0.0]),
            mt,
        ),
        (
            "upper_trunk",
            np.array([x_axis, y_cerv - seg["upper_trunk"]["com_pct"] / 100 * ut, 0.0]),
            ut,
        ),
        (
            "head",
            np.array([x_axis, y_cerv + head - seg["head"]["com_pct"] / 100 * head, 0.0]),
            head,
        ),
    ]
    sjc_y = y_cerv - dim["shoulder_below_cerv"] * ut
    sjc_z = dim["shoulder_lateral"] * dim["biacromial_width"] * H
    ua, fa_len, hand = L("upper_arm"), L("forearm"), L("hand")
    for side in (1.0, -1.0):
        y = sjc_y
        for s, ln in (("upper_arm", ua), ("forearm", fa_len), ("hand", hand)):
            parts.append(
                (s, np.array([x_axis, y - seg[s]["com_pct"] / 100 * ln, side * sjc_z]), ln)
            )
            y -= ln
    frac["torso"], com["torso"], S["torso"] = _lumped(parts, pct, radii)
    ref["torso_parts"] = [s for s, _, _ in parts]

    # Thigh and shank.
    for body, s, ln in (("femur", "thigh", thigh), ("tibia", "shank", shank)):
        frac[body] = pct(s)
        com[body] = np.array([0.0, -seg[s]["com_pct"] / 100 * ln, 0.0])
        S[body] = radii(s, pct(s), ln)

    # Foot = talus + calcn + toes (construction shares); whole-foot mass centre as de Leva's.
    m_f = pct("foot")
    g = seg["foot"]
    # The foot's long axis is x: de Leva's longitudinal radius is about x, sagittal about y.
    ixx, iyy, izz = (
        m_f * (r / 100 * foot_len) ** 2 for r in (g["r_long_pct"], g["r_sag_pct"], g["r_trans_pct"])
    )
    s_f = 0.5 * np.array([iyy + izz - ixx, ixx + izz - iyy, ixx + iyy - izz])
    c_f = np.array(
        [g["com_pct"] / 100 * foot_len, dim["foot_com_height"] * ankle_h, 0.0]
    )  # calcn frame

    if segment_table.startswith("dumas2007"):
        geom = {
            "stature": H,
            "ankle_height": ankle_h,
            "lumbar": lumbar,
            "sjc": (x_axis, sjc_y, sjc_z),
            "thigh": thigh,
            "shank": shank,
            "ankle_c": ankle_c,
            "mtp_c": mtp_c,
        }
        sex = "female" if segment_table.endswith("female") else "male"
        frac, com, S, m_f, c_f, s_f, parts_names = _dumas_inertials(geom, sex)
        ref["torso_parts"] = parts_names
    m_ta, m_to = dim["talus_mass_fraction"] * m_f, dim["toes_mass_fraction"] * m_f
    m_c = m_f - m_ta - m_to
    toe_len = foot_len - mtp_c[0]
    c_to = np.array([0.4 * toe_len, -0.5 * mtp_c[1], 0.0])  # toes frame
    c_ta = np.zeros(3)  # talus mass centre at the ankle centre
    c_c = (m_f * c_f - m_ta * (ankle_c + c_ta) - m_to * (mtp_c + c_to)) / m_c
    frac.update(talus=m_ta, calcn=m_c, toes=m_to)
    com.update(talus=c_ta, calcn=c_c, toes=c_to)
    S["calcn"] = s_f * (m_c / m_f)
    S["talus"] = m_ta * (0.2 * ankle_h) ** 2 * np.ones(3)
    S["toes"] = m_to * np.array(
        [(0.3 * toe_len) ** 2, (0.15 * ankle_h) ** 2, (0.25 * ref["foot_width"]) ** 2]
    )

    fr: dict[str, float] = {}
    cm: dict[str, np.ndarray] = {}
    sm: dict[str, np.ndarray] = {}
    for b in BODIES:
        base = b[:-2] if b.endswith(("_r", "_l")) else b
        fr[b] = frac[base]
        c = com[base].copy()
        if b.endswith("_l"):
            c[2] = -c[2]
        cm[b] = c
        sm[b] = S[base].copy()
    return ref, fr, cm, sm


def _dumas_inertials(geom: dict, sex: str):
    """Masses (fractions of body mass), mass centres and per-axis second moments of the pelvis,
    torso, femur and tibia, and the whole foot (fraction, mass centre in the calcn frame, second
    moments), from Dumas, Cheze & Verriest 2007 (J Biomech 40:543, Table 2).

    Segment lengths: the thigh and leg are the model's own joint-centre distances, the foot the
    ankle-centre to MTP-centre distance; the trunk segments (pelvis LJC-HJC, torso CJC-LJC, head
    CJC-vertex) and the arms are Dumas's mean lengths scaled so that head + torso + pelvis + thigh
    + leg + ankle height equal the stature (construction, as for de Leva). Construction: the
    segment axes are the model's body axes (x anterior, y up, z right), the trunk segments' origins
    (LJC, CJC) lie on the vertical through the hip joint centres, the pelvis, torso and head
    mass centres are put in the mid-sagittal plane (z = 0), the arms hang from the model's
    shoulder centres, and only the principal (diagonal) radii of gyration are used (the products
    of inertia of the table are not).
    """
    seg = _dumas_segments(sex)
    total = sum(
        seg[s]["mass_pct"] * (1 if s in ("head_neck", "torso", "pelvis") else 2) for s in seg
    )

    def pct(s: str) -> float:  # normalised so that the fractions sum to 1
        return seg[s]["mass_pct"] / total

    def c(s: str, length: float, side: float = 1.0) -> np.ndarray:
        g = seg[s]
        return np.array([g["com_x_pct"], g["com_y_pct"], side * g["com_z_pct"]]) / 100 * length

    def moments(s: str, m: float, length: float) -> np.ndarray:
        g = seg[s]
        ixx, iyy, izz = (
            m * (g[k] / 100 * length) ** 2 for k in ("r_xx_pct", "r_yy_pct", "r_zz_pct")
        )
        return 0.5 * np.array([iyy + izz - ixx, ixx + izz - iyy, ixx + iyy - izz])

    stack = sum(seg[s]["length_mm"] for s in ("head_neck", "torso", "pelvis", "thigh", "leg"))
    k = (geom["stature"] - geom["ankle_height"]) / (stack / 1000.0)

    def L(s: str) -> float:
        return seg[s]["length_mm"] / 1000.0 * k

    frac: dict[str, float] = {}
    com: dict[str, np.ndarray] = {}
    S: dict[str, np.ndarray] = {}
    # Pelvis (pelvis frame, origin at the hip joint centres): origin LJC at the pelvis length above.
    ljc = np.array([0.0, L("pelvis"), 0.0])
    frac["pelvis"] = pct("pelvis")
    com["pelvis"] = ljc + c("pelvis", L("pelvis")) * np.array([1.0, 1.0, 0.0])
    S["pelvis"] = moments("pelvis", pct("pelvis"), L("pelvis"))
    # Torso = torso + head and neck + both arms (torso frame, origin at the model's lumbar joint).
    cjc = ljc + np.array([0.0, L("torso"), 0.0]) - geom["lumbar"]
    mid = np.array([1.0, 1.0, 0.0])
    parts = [
        ("torso", cjc + c("torso", L("torso")) * mid, L("torso")),
        ("head_neck", cjc + c("head_neck", L("head_neck")) * mid, L("head_neck")),
    ]
    x_axis, sjc_y, sjc_z = geom["sjc"]
    for side in (1.0, -1.0):
        o = np.array([x_axis, sjc_y, side * sjc_z])
        for s in ("arm", "forearm", "hand"):
            parts.append((s, o + c(s, L(s), side), L(s)))
            o = o - np.array([0.0, L(s), 0.0])
    frac["torso"], com["torso"], S["torso"] = _lumped(parts, pct, moments)
    # Thigh and leg (right side; the left is mirrored by the caller).
    for body, s, ln in (("femur", "thigh", geom["thigh"]), ("tibia", "leg", geom["shank"])):
        frac[body] = pct(s)
        com[body] = c(s, ln)
        S[body] = moments(s, pct(s), ln)
    # Foot (calcn frame): origin at the ankle centre, length to the MTP centre.
    lf = float(np.linalg.norm(geom["mtp_c"] - geom["ankle_c"]))
    m_f = pct("foot")
    c_f = geom["ankle_c"] + c("foot", lf)
    s_f = moments("foot", m_f, lf)
    return frac, com, S, m_f, c_f, s_f, [s for s, _, _ in parts]


def default_parameters(
    height: float,
    mass: float,
    foot_length: float | None = None,
    segment_table: str = "deleva1996",
) -> DefaultModelParameters:
    """The default model's parameters for a subject of given stature [m] and mass [kg].

    Masses scale with body mass (the fractions of ``segment_table``: ``"deleva1996"``, de Leva 1996
    males; ``"dumas2007"`` / ``"dumas2007_female"``, Dumas et al. 2007 males / females), lengths with
    stature (the foot's length with ``foot_length`` when given, its height and width with stature),
    inertias as mass x length^2.

    Raises:
        ValueError: a non-positive height, mass or foot length, or an unknown segment table.
    """
    if not (height > 0 and mass > 0):
        raise ValueError(f"height and mass must be positive; got {height} m, {mass} kg")
    ref, frac, com, s_unit = _reference(segment_table)
    s = height / float(ref["stature"])
    fl = float(ref["foot_length"]) * s if foot_length is None else float(foot_length)
    if not fl > 0:
        raise ValueError(f"foot_length must be positive; got {foot_length}")
    sf = fl / float(ref["foot_length"])
    scale = {}
    for b in BODIES:
        if b.startswith(("talus", "calcn", "toes")):
            scale[b] = np.array([sf, s, s])
        else:
            scale[b] = np.array([s, s, s])
    body_mass = {b: frac[b] * mass for b in BODIES}
    # Second moments: per unit body mass at the reference, times mass, times scale^2 per axis.
    sm = {b: s_unit[b] * mass * scale[b] ** 2 for b in BODIES}
    dim = _dimensions()
    return DefaultModelParameters(
        patella_radius=dim["patella_radius"] * float(ref["stature"]) / dim["reference_stature"],
        patella_angle0=math.radians(dim["patella_angle_extended"]),
        patella_rate=dim["patella_rate"],
        height=float(height),
        mass=float(mass),
        body_mass=body_mass,
        body_com=com,
        body_second_moments=sm,
        scale=scale,
        ref=ref,
        segment_table=segment_table,
    )
