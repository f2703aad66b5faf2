//! PROJ strings as a list of `+key=value` tokens: the corrections between what `proj4wkt`
//! writes and what `proj4rs` reads, the prime meridian folded into the central meridian, and
//! the human names of methods and units.

use std::fmt;

/// A PROJ string, token by token (`+proj=tmerc` → `("proj", Some("tmerc"))`).
#[derive(Debug, Clone, PartialEq, Default)]
pub(super) struct ProjString(Vec<(String, Option<String>)>);

/// Named prime meridians, degrees east of Greenwich (PROJ's `pj_prime_meridians` table).
const PRIME_MERIDIANS: [(&str, f64); 14] = [
    ("greenwich", 0.0),
    ("lisbon", -9.131906111111),
    ("paris", 2.337229166667),
    ("bogota", -74.080916666667),
    ("madrid", -3.687938888889),
    ("rome", 12.452333333333),
    ("bern", 7.439583333333),
    ("jakarta", 106.807719444444),
    ("ferro", -17.666666666667),
    ("brussels", 4.367975),
    ("stockholm", 18.058277777778),
    ("athens", 23.7163375),
    ("oslo", 10.722916666667),
    ("copenhagen", 12.57788),
];

impl ProjString {
    /// Splits a PROJ string at white space; tokens without `+` are kept as flags.
    pub fn parse(s: &str) -> ProjString {
        let tokens = s
            .split_whitespace()
            .map(|t| {
                let t = t.trim_start_matches('+');
                match t.split_once('=') {
                    Some((k, v)) => (k.to_owned(), Some(v.to_owned())),
                    None => (t.to_owned(), None),
                }
            })
            .collect();
        ProjString(tokens)
    }

    /// Fixes what `proj4rs` reads differently from `proj4wkt`'s output: drops empty keys
    /// and the no-op `no_defs`, `wktext` and `type` tokens, writes the scale factor `k_0`
    /// as `k` (`proj4rs` reads `k` and `k0` only, so an LCC 1SP scale factor would be lost)
    /// and a sphere's `rf=0` as `b=a`.
    pub fn tidied(mut self) -> ProjString {
        self.0
            .retain(|(k, _)| !k.is_empty() && !matches!(k.as_str(), "no_defs" | "wktext" | "type"));
        for (k, _) in &mut self.0 {
            if k == "k_0" {
                *k = "k".into();
            }
        }
        if let (Some(0.0), Some(a)) = (self.number("rf"), self.get("a").map(str::to_owned)) {
            self.remove("rf");
            self.set("b", &a);
        }
        self
    }

    /// The value of `key`.
    pub fn get(&self, key: &str) -> Option<&str> {
        self.0
            .iter()
            .find(|(k, _)| k == key)
            .and_then(|(_, v)| v.as_deref())
    }

    /// Whether `key` is present (with or without a value).
    pub fn has(&self, key: &str) -> bool {
        self.0.iter().any(|(k, _)| k == key)
    }

    /// The value of `key` as a number.
    pub fn number(&self, key: &str) -> Option<f64> {
        self.get(key).and_then(|v| v.parse().ok())
    }

    /// Sets `key` to `value`, adding it at the end if missing.
    pub fn set(&mut self, key: &str, value: &str) {
        match self.0.iter_mut().find(|(k, _)| k == key) {
            Some((_, v)) => *v = Some(value.into()),
            None => self.0.push((key.into(), Some(value.into()))),
        }
    }

    /// Removes `key`.
    pub fn remove(&mut self, key: &str) {
        self.0.retain(|(k, _)| k != key);
    }

    /// Adds `degrees` to the longitude `key` (a central meridian given east of a prime
    /// meridian becomes one east of Greenwich). `false` when the value is not a plain number.
    pub fn shift_longitude(&mut self, key: &str, degrees: f64) -> bool {
        if degrees == 0.0 {
            return true;
        }
        let old = match self.get(key) {
            None => 0.0,
            Some(v) => match v.parse::<f64>() {
                Ok(x) => x,
                Err(_) => return false,
            },
        };
        self.set(key, &format!("{:?}", old + degrees));
        true
    }

    /// Takes `+pm` out: its longitude in degrees east of Greenwich (a number or one of
    /// PROJ's names), `Err` with the value when neither.
    pub fn take_prime_meridian(&mut self) -> Result<f64, String> {
        let Some(v) = self.get("pm").map(str::to_owned) else {
            return Ok(0.0);
        };
        self.remove("pm");
        let named = PRIME_MERIDIANS
            .iter()
            .find(|(n, _)| n.eq_ignore_ascii_case(&v))
            .map(|(_, d)| *d);
        named.or_else(|| v.parse().ok()).ok_or(v)
    }
}

impl fmt::Display for ProjString {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, (k, v)) in self.0.iter().enumerate() {
            if i > 0 {
                f.write_str(" ")?;
            }
            match v {
                Some(v) => write!(f, "+{k}={v}")?,
                None => write!(f, "+{k}")?,
            }
        }
        Ok(())
    }
}

/// The method of a `proj4rs` projection, by its PROJ name, for descriptions.
pub(super) fn method_label(projname: &str, proj: &ProjString) -> String {
    let lcc = || match proj.get("lat_2") {
        Some(l2) if Some(l2) != proj.get("lat_1") => "Lambert conformal conic (2SP)",
        _ => "Lambert conformal conic (1SP)",
    };
    match projname {
        "utm" => {
            let zone = proj.get("zone").unwrap_or("?");
            let hemi = if proj.has("south") { 'S' } else { 'N' };
            format!("Transverse Mercator, UTM zone {zone}{hemi}")
        }
        "tmerc" | "etmerc" => "Transverse Mercator".into(),
        "lcc" => lcc().into(),
        "merc" => "Mercator".into(),
        "webmerc" => "Popular Visualisation Pseudo Mercator".into(),
        "aea" | "leac" => "Albers equal area".into(),
        "laea" => "Lambert azimuthal equal area".into(),
        "sterea" => "Oblique stereographic".into(),
        "stere" | "ups" => "Stereographic".into(),
        "somerc" => "Swiss oblique Mercator".into(),
        "geocent" | "cart" => "geocentric".into(),
        "moll" => "Mollweide".into(),
        "eqc" => "Equidistant cylindrical".into(),
        "geos" => "Geostationary satellite view".into(),
        other => other.into(),
    }
}

/// A linear unit by its size in metres.
pub(super) fn linear_unit_label(to_meter: f64) -> String {
    let near = |x: f64| (to_meter - x).abs() < 1e-12;
    if near(1.0) {
        "metre".into()
    } else if near(0.3048) {
        "foot".into()
    } else if near(1200.0 / 3937.0) {
        "US survey foot".into()
    } else if near(1000.0) {
        "kilometre".into()
    } else {
        format!("unit of {to_meter} m")
    }
}

/// An angular unit by its size in radians.
pub(super) fn angle_unit_label(to_radian: f64) -> String {
    let near = |x: f64| (to_radian - x).abs() < 1e-15;
    if near(std::f64::consts::PI / 180.0) {
        "degree".into()
    } else if near(std::f64::consts::PI / 200.0) {
        "grad".into()
    } else if near(1.0) {
        "radian".into()
    } else {
        format!("unit of {to_radian} rad")
    }
}
