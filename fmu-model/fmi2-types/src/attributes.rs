//! The values of a modelDescription.xml variable's `causality`, `variability` and
//! `initial` attributes, as the export layer writes them and the master reads them. FMI
//! 2.0 and 3.0 spell them alike; 3.0 adds `structuralParameter`, which the master reads
//! as a parameter and the export layer never writes.

/// An attribute's values as an enum with its XML spelling both ways: `as_str` writes it,
/// `FromStr` reads it, an unknown value's error quoting it in backticks as serde's
/// "unknown variant" does (the master's XML errors find the element by that quote).
macro_rules! attribute_values {
    ($(#[$doc:meta])* $name:ident, $attribute:literal {
        $($(#[$variant_doc:meta])* $variant:ident = $text:literal,)*
    }) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub enum $name {
            $($(#[$variant_doc])* $variant,)*
        }

        impl $name {
            /// Every value, in the standard's order.
            pub const ALL: &'static [$name] = &[$($name::$variant,)*];

            /// The value as modelDescription.xml spells it.
            pub const fn as_str(self) -> &'static str {
                match self {
                    $($name::$variant => $text,)*
                }
            }
        }

        impl std::str::FromStr for $name {
            type Err = String;
            fn from_str(text: &str) -> Result<$name, String> {
                match text {
                    $($text => Ok($name::$variant),)*
                    _ => Err(format!(
                        concat!("unknown ", $attribute, " `{}`, expected one of {}"),
                        text,
                        [$($text),*].join(", ")
                    )),
                }
            }
        }

        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.as_str())
            }
        }
    };
}

attribute_values! {
    /// `causality`; absent means `local`.
    Causality, "causality" {
        Parameter = "parameter",
        CalculatedParameter = "calculatedParameter",
        Input = "input",
        Output = "output",
        Local = "local",
        /// The independent variable (time); FMI 3.0 declares it, 2.0 may.
        Independent = "independent",
    }
}

attribute_values! {
    /// `variability`; absent means `continuous` (FMI 2.0; FMI 3.0's default depends on
    /// the type).
    Variability, "variability" {
        Constant = "constant",
        Fixed = "fixed",
        Tunable = "tunable",
        Discrete = "discrete",
        Continuous = "continuous",
    }
}

attribute_values! {
    /// `initial`; absent means what the causality and variability imply.
    Initial, "initial" {
        Exact = "exact",
        Approx = "approx",
        Calculated = "calculated",
    }
}

#[cfg(test)]
mod tests {
    use super::{Causality, Initial, Variability};

    #[test]
    fn every_value_reads_back_and_an_unknown_one_is_quoted() {
        for c in Causality::ALL {
            assert_eq!(c.as_str().parse::<Causality>(), Ok(*c));
        }
        for v in Variability::ALL {
            assert_eq!(v.as_str().parse::<Variability>(), Ok(*v));
        }
        for i in Initial::ALL {
            assert_eq!(i.as_str().parse::<Initial>(), Ok(*i));
        }
        let e = "ouput".parse::<Causality>().unwrap_err();
        assert!(
            e.starts_with("unknown causality `ouput`, expected one of parameter, "),
            "{e}"
        );
    }
}
