//! The coating file (TOML): per-link settings over defaults, checked.

use super::*;
use serde::{Deserialize, Serialize};

/// Per-link settings of a coating file; every field optional (defaults below).
/// How a dent propagates through an element's zone (the coating's `mode`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Propagation {
    Intuitive,
    Geometric,
}

impl std::str::FromStr for Propagation {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "intuitive" => Ok(Self::Intuitive),
            "geometric" => Ok(Self::Geometric),
            m => Err(format!("'{m}' is not 'intuitive' or 'geometric'")),
        }
    }
}

impl<'de> Deserialize<'de> for Propagation {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        String::deserialize(d)?
            .parse()
            .map_err(serde::de::Error::custom)
    }
}

#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LinkSettings {
    /// Coat this link (default: links with mass).
    pub coated: Option<bool>,
    /// Test this link's flesh for contacts (default true). `false`: the flesh is simulated and
    /// drawn but never touches anything (a link that cannot reach anything in the user's
    /// scene, or whose contacts do not matter to them), and costs no contact tests.
    pub collides: Option<bool>,
    /// Rings along the tube (default 6) and samples per ring (default 12).
    pub rings: Option<usize>,
    pub samples: Option<usize>,
    /// Automatic resolution (default false): the link is also coated at `fine_rings` ×
    /// `fine_samples` (default twice `rings` and `samples`), and the simulation uses that finer
    /// flesh while something is near the link, the coarse one elsewhere (state carried over).
    /// Explicit per-cylinder stiffness, damping and mass are scaled for the fine flesh so that
    /// the link's totals stay the same; explicit `zones` apply to the coarse flesh only.
    pub auto_resolution: Option<bool>,
    pub fine_rings: Option<usize>,
    pub fine_samples: Option<usize>,
    /// The mean cylinder's radial stiffness, N/m (default: the link's weight on an eighth of
    /// its cylinders compresses them by 5 % of its mean radius); each cylinder gets its share
    /// by the skin area it stands for.
    pub stiffness: Option<f64>,
    /// Or the flesh as a material: its stiffness per unit of skin area (a foundation modulus,
    /// N/m³: a face of area A pressed d into it carries `stiffness_per_area · A · d`), or
    /// Young's modulus (Pa) and the layer's thickness (m), whose ratio that is. One of the
    /// three ways per table; a link's table overrides `[defaults]`' whichever it uses.
    pub stiffness_per_area: Option<f64>,
    pub young_modulus: Option<f64>,
    pub thickness: Option<f64>,
    /// Damping per cylinder, N·s/m; or as a ratio of critical (default ratio 0.5).
    pub damping: Option<f64>,
    pub damping_ratio: Option<f64>,
    /// Mass per cylinder, kg (default: 10 % of the link's mass, shared).
    pub mass: Option<f64>,
    /// `intuitive` (default) or `geometric`.
    pub mode: Option<Propagation>,
    /// Intuitive mode's coefficient, |kappa| < 1 (default -0.3: volume-preserving bulge).
    pub kappa: Option<f64>,
    /// Geometric mode's blend, 0 = constant volume … 1 = constant area (default 0).
    pub area_weight: Option<f64>,
    /// Neighbours per propagation zone (default 4).
    pub zone_size: Option<usize>,
    /// Explicit propagation zones: cylinder index (ring × samples + sample, as a string key)
    /// → the cylinders it propagates to; the others keep the default zone.
    pub zones: Option<BTreeMap<String, Vec<usize>>>,
    /// Scale of the sampled radii (default 1).
    pub radius_scale: Option<f64>,
    /// One-sided flesh: a link-frame vector `v`; each sample's radius is scaled by
    /// `1 + max(0, d·v)` (d its radial direction), so the flesh is `1 + |v|` times as thick
    /// on the side `v` points to and unchanged on the other half (default none). Makes a
    /// joint's angle limits differ in its two directions.
    pub thicken: Option<[f64; 3]>,
    /// Coulomb friction of this link's flesh, kinetic and static (≥ kinetic; default: the
    /// scene body's `friction` and `static_friction`). A contact uses the larger of its two
    /// sides'; a fingertip can grip harder than the arm it is on.
    pub friction: Option<f64>,
    pub static_friction: Option<f64>,
}

impl LinkSettings {
    /// `self` with the unset fields taken from `base`.
    pub(super) fn over(&self, base: &LinkSettings) -> LinkSettings {
        // The stiffness is set one way: a table that sets it takes none of the base's.
        let base = &if self.sets_stiffness() {
            LinkSettings {
                stiffness: None,
                stiffness_per_area: None,
                young_modulus: None,
                thickness: None,
                ..base.clone()
            }
        } else {
            base.clone()
        };
        macro_rules! pick {
            ($($f:ident),*) => { LinkSettings { $($f: self.$f.clone().or_else(|| base.$f.clone())),* } };
        }
        pick!(
            coated,
            collides,
            rings,
            samples,
            auto_resolution,
            fine_rings,
            fine_samples,
            stiffness,
            stiffness_per_area,
            young_modulus,
            thickness,
            damping,
            damping_ratio,
            mass,
            mode,
            kappa,
            area_weight,
            zone_size,
            zones,
            radius_scale,
            thicken,
            friction,
            static_friction
        )
    }

    /// Whether it sets the stiffness (any of its three ways).
    fn sets_stiffness(&self) -> bool {
        self.stiffness.is_some()
            || self.stiffness_per_area.is_some()
            || self.young_modulus.is_some()
            || self.thickness.is_some()
    }

    /// The foundation modulus these settings give, N/m³ (`None`: the stiffness per cylinder,
    /// or the default).
    pub fn modulus(&self) -> Option<f64> {
        self.stiffness_per_area
            .or(match (self.young_modulus, self.thickness) {
                (Some(e), Some(h)) => Some(e / h),
                _ => None,
            })
    }
}

/// A coating file (TOML): `[defaults]` then `[links.NAME]` tables.
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CoatingFile {
    #[serde(default)]
    pub defaults: LinkSettings,
    #[serde(default)]
    pub links: BTreeMap<String, LinkSettings>,
    /// Where it was read from (for messages).
    #[serde(skip)]
    pub path: PathBuf,
}

#[derive(Debug, thiserror::Error)]
pub enum CoatError {
    #[error("{file}: {msg}")]
    File { file: String, msg: String },
    #[error("{file}: {table}.{field}: {msg}")]
    Field {
        file: String,
        table: String,
        field: String,
        msg: String,
    },
    #[error("link '{link}': {msg}")]
    Link { link: String, msg: String },
}

impl CoatingFile {
    pub fn read(path: &Path) -> Result<CoatingFile, CoatError> {
        let text = std::fs::read_to_string(path).map_err(|e| CoatError::File {
            file: path.display().to_string(),
            msg: format!("cannot read the coating file: {e}"),
        })?;
        Self::parse(&text, path)
    }

    /// A coating from TOML text (`path` names it in messages), checked.
    pub fn parse(text: &str, path: &Path) -> Result<CoatingFile, CoatError> {
        let file = path.display().to_string();
        let mut c: CoatingFile = toml::from_str(text).map_err(|e| CoatError::File {
            file: file.clone(),
            msg: format!("not a valid coating file: {}", e.to_string().trim()),
        })?;
        c.path = path.to_path_buf();
        c.validate()?;
        Ok(c)
    }

    pub fn validate(&self) -> Result<(), CoatError> {
        let file = self.path.display().to_string();
        let tables = std::iter::once(("defaults".to_string(), &self.defaults))
            .chain(self.links.iter().map(|(k, v)| (format!("links.{k}"), v)));
        for (table, s) in tables {
            let err = |field: &str, msg: String| CoatError::Field {
                file: file.clone(),
                table: table.clone(),
                field: field.into(),
                msg,
            };
            let positive = |field: &str, v: Option<f64>| match v {
                Some(x) if !(x > 0.0) || !x.is_finite() => {
                    Err(err(field, format!("must be a positive number, got {x}")))
                }
                _ => Ok(()),
            };
            positive("stiffness", s.stiffness)?;
            positive("stiffness_per_area", s.stiffness_per_area)?;
            positive("young_modulus", s.young_modulus)?;
            positive("thickness", s.thickness)?;
            let ways = [
                s.stiffness.is_some(),
                s.stiffness_per_area.is_some(),
                s.young_modulus.is_some() || s.thickness.is_some(),
            ];
            if ways.iter().filter(|&&w| w).count() > 1 {
                return Err(err(
                    "stiffness_per_area",
                    "set the stiffness one way: stiffness (per cylinder), stiffness_per_area, \
                     or young_modulus with thickness"
                        .into(),
                ));
            }
            if s.young_modulus.is_some() != s.thickness.is_some() {
                let (field, other) = if s.young_modulus.is_some() {
                    ("young_modulus", "thickness")
                } else {
                    ("thickness", "young_modulus")
                };
                return Err(err(
                    field,
                    format!("needs {other} too (their ratio is the stiffness per area)"),
                ));
            }
            positive("mass", s.mass)?;
            positive("radius_scale", s.radius_scale)?;
            if let Some(v) = s.thicken {
                if v.iter().any(|x| !x.is_finite()) {
                    return Err(err("thicken", format!("must be finite, got {v:?}")));
                }
            }
            for (f, v) in [
                ("damping", s.damping),
                ("damping_ratio", s.damping_ratio),
                ("friction", s.friction),
                ("static_friction", s.static_friction),
            ] {
                if let Some(x) = v {
                    if !(x >= 0.0) || !x.is_finite() {
                        return Err(err(f, format!("must be ≥ 0, got {x}")));
                    }
                }
            }
            if let (Some(st), Some(k)) = (s.static_friction, s.friction) {
                if st < k {
                    return Err(err(
                        "static_friction",
                        format!("must be ≥ friction ({k}), got {st}"),
                    ));
                }
            }
            if let Some(k) = s.kappa {
                if !(k > -1.0 && k < 1.0) {
                    return Err(err("kappa", format!("must be in (-1, 1), got {k}")));
                }
            }
            if let Some(w) = s.area_weight {
                if !(0.0..=1.0).contains(&w) {
                    return Err(err("area_weight", format!("must be in [0, 1], got {w}")));
                }
            }
            for (key, value, min) in [
                ("samples", s.samples, 3),
                ("rings", s.rings, 1),
                ("fine_samples", s.fine_samples, 3),
                ("fine_rings", s.fine_rings, 1),
            ] {
                if let Some(n) = value.filter(|&n| n < min) {
                    return Err(err(key, format!("must be at least {min}, got {n}")));
                }
            }
        }
        Ok(())
    }
}
