//! The names the files and the command line share: which inverse model plans a
//! move, which plant simulates it, which integrator drives a reference plant.
//!
//! Only the vocabulary lives here (parsing, printing, serde); what each model
//! or plant does is the planning and plant layers' business.

/// An unknown name for one of the kinds below.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{kind} \"{value}\": expected one of {expected}")]
pub struct KindError {
    /// What was being named (`model`, `plant`, …).
    pub kind: &'static str,
    /// The text given.
    pub value: String,
    /// The accepted names, comma-separated.
    pub expected: String,
}

/// A closed set of names (an enum of unit variants): what the command line
/// offers as possible values and what files spell.
pub trait Kind:
    Copy + Eq + std::fmt::Display + std::str::FromStr<Err = KindError> + Send + Sync + 'static
{
    /// Every value, in the order the help lists them.
    fn all() -> &'static [Self];
    /// The name used in files and on the command line.
    fn name(self) -> &'static str;
    /// One line on what the value means (the command line's help shows it).
    fn help(self) -> &'static str;
}

/// Declares a [`Kind`] enum: serde in snake case, `Display`, `FromStr`
/// (the deriving crate needs `serde`).
#[macro_export]
macro_rules! kind_enum {
    ($(#[$meta:meta])* $name:ident, $what:literal, { $($variant:ident => $text:literal, $help:literal);+ $(;)? }) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
        #[serde(rename_all = "snake_case")]
        pub enum $name {
            $(#[doc = $help] $variant),+
        }

        impl $name {
            /// Every value, in the order the help lists them.
            pub const ALL: &'static [$name] = &[$($name::$variant),+];

            /// The name used in files and on the command line.
            pub fn name(self) -> &'static str {
                match self {
                    $($name::$variant => $text),+
                }
            }
        }

        impl $crate::Kind for $name {
            fn all() -> &'static [Self] {
                $name::ALL
            }
            fn name(self) -> &'static str {
                $name::name(self)
            }
            fn help(self) -> &'static str {
                match self {
                    $($name::$variant => $help),+
                }
            }
        }

        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.name())
            }
        }

        impl std::str::FromStr for $name {
            type Err = $crate::KindError;
            fn from_str(s: &str) -> Result<Self, $crate::KindError> {
                $name::ALL
                    .iter()
                    .copied()
                    .find(|k| k.name() == s)
                    .ok_or_else(|| $crate::KindError {
                        kind: $what,
                        value: s.to_string(),
                        expected: $name::ALL.iter().map(|k| k.name()).collect::<Vec<_>>().join(", "),
                    })
            }
        }
    };
}

kind_enum!(
    /// The inverse model, by its file and command-line name (DESIGN.md, "Models").
    Model, "model", {
        Single => "single", "The SU a point mass on the MC (paper eq. 1–4).";
        Double => "double", "CC and SU point masses on a rigid link (eq. 5–7).";
        Planar => "planar", "The SU a horizontal rod on two orienting cables (eq. 8–11).";
        Spatial => "spatial", "The SU a horizontal plate on three orienting cables.";
    }
);

impl Model {
    /// Derivative order of the SU path that the CU's acceleration depends on: the
    /// smoothness this model needs for a continuous CU acceleration.
    pub fn required_smoothness(self) -> usize {
        match self {
            Model::Single => 4,
            _ => 6,
        }
    }

    /// Number of orienting cables.
    pub fn orienting_cables(self) -> usize {
        match self {
            Model::Single | Model::Double => 0,
            Model::Planar => 2,
            Model::Spatial => 3,
        }
    }

    /// Whether the model has a cable connector.
    pub fn has_cc(self) -> bool {
        self != Model::Single
    }
}

kind_enum!(
    /// Which plant to simulate.
    PlantKind, "plant", {
        Single => "single", "The reference single pendulum (f64, minimal coordinates).";
        Double => "double", "The reference double pendulum (f64, minimal coordinates).";
        Rapier => "rapier", "The whole platform in rapier3d: CU, MC, CC, three orienting ropes, the SU plate, fans, room.";
    }
);

impl PlantKind {
    /// The inverse model that describes this plant: what a plan for it is made
    /// with unless the user says otherwise.
    pub fn own_model(self) -> Model {
        match self {
            PlantKind::Single => Model::Single,
            PlantKind::Double => Model::Double,
            PlantKind::Rapier => Model::Spatial,
        }
    }
}

kind_enum!(
    /// Which integrator drives a reference plant.
    Integrator, "integrator", {
        Rk4 => "rk4", "Fixed-step classical Runge–Kutta, one step per plant step.";
        Dopri5 => "dopri5", "Adaptive Dormand–Prince 5(4) within each plant step.";
    }
);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_through_from_str_and_serde() {
        for m in Model::ALL {
            assert_eq!(m.name().parse::<Model>(), Ok(*m));
            assert_eq!(
                serde_json::to_string(m).ok(),
                Some(format!("\"{}\"", m.name()))
            );
        }
        for p in PlantKind::ALL {
            assert_eq!(p.name().parse::<PlantKind>(), Ok(*p));
            assert_eq!(
                serde_json::to_string(p).ok(),
                Some(format!("\"{}\"", p.name()))
            );
        }
        for i in Integrator::ALL {
            assert_eq!(i.name().parse::<Integrator>(), Ok(*i));
        }
        let e = "triple".parse::<Model>().unwrap_err();
        assert_eq!(
            e.to_string(),
            "model \"triple\": expected one of single, double, planar, spatial"
        );
    }
}
