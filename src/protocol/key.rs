//! Typed keys of protocol outcomes: which protocol, direction and sweep a series or a measured
//! value belongs to, and which quantity (with its unit) a value is.
//!
//! The string form (`twitch.df.contraction_time`, `isokinetic.pf.shortening_120.peak_torque`,
//! `isokinetic.df` for a series) is what the CLI prints, the series files are named by and
//! `paper.toml` refers to. It is written in one place ([`std::fmt::Display`], cached at
//! construction) and read in one place ([`std::str::FromStr`]); keys order by it, so every
//! listing keeps the order of the strings.

use std::borrow::Borrow;
use std::cmp::Ordering;
use std::fmt;
use std::str::FromStr;

use crate::spec::protocols::Mode;

/// A measured quantity, with its unit (SI; degrees where the name says so).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Quantity {
    /// Largest torque of the run (N m).
    PeakTorque,
    /// Time of the peak (s).
    PeakTime,
    /// Torque at t = 0 (N m).
    RestingTorque,
    /// The test angle (rad).
    Angle,
    /// Onset to peak torque of a twitch (s).
    ContractionTime,
    /// Peak to the first fall to half the peak (s).
    HalfRelaxationTime,
    /// Onset to the first rise through `t50_fraction` of the peak (s).
    T50,
    /// Coordinate at the peak torque (deg).
    PeakAngleDeg,
    /// Mean power over the power window (W).
    Power,
}

impl Quantity {
    pub const ALL: [Quantity; 9] = [
        Quantity::PeakTorque,
        Quantity::PeakTime,
        Quantity::RestingTorque,
        Quantity::Angle,
        Quantity::ContractionTime,
        Quantity::HalfRelaxationTime,
        Quantity::T50,
        Quantity::PeakAngleDeg,
        Quantity::Power,
    ];

    /// The name in keys.
    pub fn name(self) -> &'static str {
        match self {
            Quantity::PeakTorque => "peak_torque",
            Quantity::PeakTime => "peak_time",
            Quantity::RestingTorque => "resting_torque",
            Quantity::Angle => "angle",
            Quantity::ContractionTime => "contraction_time",
            Quantity::HalfRelaxationTime => "half_relaxation_time",
            Quantity::T50 => "t50",
            Quantity::PeakAngleDeg => "peak_angle_deg",
            Quantity::Power => "power",
        }
    }

    /// The unit of the value.
    pub fn unit(self) -> &'static str {
        match self {
            Quantity::PeakTorque | Quantity::RestingTorque => "N m",
            Quantity::PeakTime
            | Quantity::ContractionTime
            | Quantity::HalfRelaxationTime
            | Quantity::T50 => "s",
            Quantity::Angle => "rad",
            Quantity::PeakAngleDeg => "deg",
            Quantity::Power => "W",
        }
    }

    fn from_name(s: &str) -> Option<Self> {
        Quantity::ALL.into_iter().find(|q| q.name() == s)
    }
}

/// One run of an isokinetic sweep: its mode and speed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sweep {
    pub mode: Mode,
    /// rad/s
    pub speed: f64,
}

impl Sweep {
    /// The speed in deg/s as the key writes it (whole degrees when within 1e-9 of one).
    pub fn speed_deg_s(&self) -> f64 {
        // The key's own digits: the value a reader of the key gets back.
        fmt_speed(self.speed).parse().unwrap_or(f64::NAN)
    }
}

impl fmt::Display for Sweep {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}_{}", self.mode.name(), fmt_speed(self.speed))
    }
}

/// `120` for 120 deg/s; three decimals when the speed is not a whole number of deg/s.
pub fn fmt_speed(speed: f64) -> String {
    let d = speed.to_degrees();
    if (d - d.round()).abs() < 1e-9 {
        format!("{}", d.round() as i64)
    } else {
        format!("{d:.3}")
    }
}

/// Which curve: protocol, tested direction and, for an isokinetic run, its sweep.
#[derive(Clone, Debug)]
pub struct SeriesKey {
    protocol: String,
    direction: String,
    sweep: Option<Sweep>,
    text: String,
}

impl SeriesKey {
    pub fn new(protocol: &str, direction: &str, sweep: Option<Sweep>) -> Self {
        let text = match &sweep {
            Some(s) => format!("{protocol}.{direction}.{s}"),
            None => format!("{protocol}.{direction}"),
        };
        SeriesKey {
            protocol: protocol.to_string(),
            direction: direction.to_string(),
            sweep,
            text,
        }
    }

    pub fn protocol(&self) -> &str {
        &self.protocol
    }

    pub fn direction(&self) -> &str {
        &self.direction
    }

    pub fn sweep(&self) -> Option<Sweep> {
        self.sweep
    }

    /// The key of `quantity` measured on this curve.
    pub fn measure(&self, quantity: Quantity) -> MeasureKey {
        MeasureKey::new(self.clone(), quantity)
    }

    pub fn as_str(&self) -> &str {
        &self.text
    }
}

/// Which value: a curve's key and the quantity measured on it.
#[derive(Clone, Debug)]
pub struct MeasureKey {
    series: SeriesKey,
    quantity: Quantity,
    text: String,
}

impl MeasureKey {
    pub fn new(series: SeriesKey, quantity: Quantity) -> Self {
        let text = format!("{}.{}", series.text, quantity.name());
        MeasureKey {
            series,
            quantity,
            text,
        }
    }

    pub fn series(&self) -> &SeriesKey {
        &self.series
    }

    pub fn quantity(&self) -> Quantity {
        self.quantity
    }

    pub fn as_str(&self) -> &str {
        &self.text
    }
}

/// Why a key's text is not a key.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("`{text}` is not an outcome key: {why} (expected `protocol.direction.quantity` or `protocol.direction.mode_speed.quantity`, quantity one of {})", quantity_names())]
pub struct KeyError {
    pub text: String,
    pub why: String,
}

fn quantity_names() -> String {
    Quantity::ALL.map(|q| format!("`{}`", q.name())).join(", ")
}

impl FromStr for SeriesKey {
    type Err = KeyError;

    /// `protocol.direction` or `protocol.direction.mode_speed`. The protocol ends at the first
    /// dot; a last part of the form `shortening_120` is the sweep.
    fn from_str(s: &str) -> Result<Self, KeyError> {
        let bad = |why: &str| KeyError {
            text: s.to_string(),
            why: why.to_string(),
        };
        let (protocol, rest) = s
            .split_once('.')
            .ok_or_else(|| bad("no `.` between the protocol and the direction"))?;
        // The sweep is the last `.shortening_<speed>` or `.lengthening_<speed>` (a speed may
        // have decimals, so not simply the part after the last dot).
        let sweep = [Mode::Shortening, Mode::Lengthening]
            .into_iter()
            .filter_map(|mode| {
                let at = rest.rfind(&format!(".{}_", mode.name()))?;
                let tag = &rest[at + 1..];
                let deg: f64 = tag[mode.name().len() + 1..].parse().ok()?;
                let speed = deg.to_radians();
                Some((at, &rest[..at], tag, Sweep { mode, speed }))
            })
            .max_by_key(|x| x.0)
            .map(|(_, dir, tag, sweep)| (dir, tag, sweep));
        let key = match sweep {
            Some((dir, tag, sweep)) => {
                let key = SeriesKey::new(protocol, dir, Some(sweep));
                if key.text != s {
                    return Err(bad(&format!(
                        "the sweep `{tag}` is written `{sweep}` in keys"
                    )));
                }
                key
            }
            None => SeriesKey::new(protocol, rest, None),
        };
        if key.protocol.is_empty() || key.direction.is_empty() {
            return Err(bad("an empty protocol or direction"));
        }
        Ok(key)
    }
}

impl FromStr for MeasureKey {
    type Err = KeyError;

    fn from_str(s: &str) -> Result<Self, KeyError> {
        let (series, quantity) = s.rsplit_once('.').ok_or_else(|| KeyError {
            text: s.to_string(),
            why: "no quantity".into(),
        })?;
        let quantity = Quantity::from_name(quantity).ok_or_else(|| KeyError {
            text: s.to_string(),
            why: format!("unknown quantity `{quantity}`"),
        })?;
        let series: SeriesKey = series.parse().map_err(|e: KeyError| KeyError {
            text: s.to_string(),
            why: e.why,
        })?;
        Ok(MeasureKey::new(series, quantity))
    }
}

macro_rules! text_key {
    ($t:ty) => {
        impl fmt::Display for $t {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                // `pad`, so that widths (`{k:<55}`) apply.
                f.pad(&self.text)
            }
        }
        impl PartialEq for $t {
            fn eq(&self, o: &Self) -> bool {
                self.text == o.text
            }
        }
        impl Eq for $t {}
        impl PartialOrd for $t {
            fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
                Some(self.cmp(o))
            }
        }
        impl Ord for $t {
            fn cmp(&self, o: &Self) -> Ordering {
                self.text.cmp(&o.text)
            }
        }
        /// Equal keys have equal text and the order is the text's, so maps keyed by keys can
        /// be searched by text.
        impl Borrow<str> for $t {
            fn borrow(&self) -> &str {
                &self.text
            }
        }
        impl serde::Serialize for $t {
            fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                s.serialize_str(&self.text)
            }
        }
        impl<'de> serde::Deserialize<'de> for $t {
            fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                let s = <String as serde::Deserialize>::deserialize(d)?;
                s.parse().map_err(serde::de::Error::custom)
            }
        }
    };
}
text_key!(SeriesKey);
text_key!(MeasureKey);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_print_as_before_and_read_back() {
        let s = SeriesKey::new("twitch", "df", None);
        assert_eq!(s.to_string(), "twitch.df");
        let k = s.measure(Quantity::ContractionTime);
        assert_eq!(k.to_string(), "twitch.df.contraction_time");
        assert_eq!(format!("{k:<30}|"), "twitch.df.contraction_time    |");
        let sweep = Sweep {
            mode: Mode::Shortening,
            speed: 120f64.to_radians(),
        };
        let s = SeriesKey::new("isokinetic", "pf", Some(sweep));
        let k = s.measure(Quantity::PeakTorque);
        assert_eq!(k.as_str(), "isokinetic.pf.shortening_120.peak_torque");
        let back: MeasureKey = k.as_str().parse().unwrap();
        assert_eq!(back, k);
        assert_eq!(back.series().sweep().unwrap().mode, Mode::Shortening);
        assert_eq!(back.series().sweep().unwrap().speed_deg_s(), 120.0);
        assert_eq!(back.series().direction(), "pf");
        assert_eq!(back.quantity().unit(), "N m");
        // Power is measured in a sweep but keyed without it.
        let p: MeasureKey = "isokinetic.df.power".parse().unwrap();
        assert_eq!(p.series().sweep(), None);
        assert_eq!(p.quantity(), Quantity::Power);
        // A non-integer speed: three decimals.
        let odd = Sweep {
            mode: Mode::Lengthening,
            speed: 12.5f64.to_radians(),
        };
        assert_eq!(odd.to_string(), "lengthening_12.500");
        assert_eq!(odd.speed_deg_s(), 12.5);
    }

    #[test]
    fn bad_keys_are_refused_with_the_reason() {
        let e = "twitch.df.contraction".parse::<MeasureKey>().unwrap_err();
        assert!(e.why.contains("unknown quantity `contraction`"), "{e}");
        let e = "twitch".parse::<SeriesKey>().unwrap_err();
        assert!(e.why.contains("no `.`"), "{e}");
        // A speed must be written as keys write it.
        let e = "isokinetic.pf.shortening_12.5.peak_torque"
            .parse::<MeasureKey>()
            .unwrap_err();
        assert!(e.why.contains("`shortening_12.500`"), "{e}");
    }

    #[test]
    fn keys_order_by_their_text() {
        let a: MeasureKey = "isokinetic.df.lengthening_120.peak_torque".parse().unwrap();
        let b: MeasureKey = "isokinetic.df.power".parse().unwrap();
        assert!(a < b, "as the strings order");
    }
}
