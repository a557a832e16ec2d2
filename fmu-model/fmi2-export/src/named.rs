//! Named access to a model's values: a model reads its parameters and inputs and writes
//! its outputs by variable name, and compares its choices as Rust enums, never as
//! indices into [`Values`] or as integers.
//!
//! [`named_variables!`](crate::named_variables) generates, from one list of (name, value
//! reference) per store, a read view (`v.track_gauge()`, an `f64`) and a write view
//! (`*out.x() = …`, a `&mut f64`) over the instance's [`Values`]; [`choice!`](crate::choice)
//! declares a choice's items once, as the [`EnumType`] of the declarations and as a Rust
//! enum converted once from the FMI Integer. The functions below are the one place the
//! value stores are indexed; [`check`] holds a view to its model's declarations (every
//! declared variable named once, each with its store, value reference and choice type).

use std::marker::PhantomData;

use crate::{EnumType, Kind, Store, Values, Variable};

/// A Rust enum whose variants are the items of a choice (or enumeration) type: the `k`-th
/// variant is the item of FMI value `k` (1-based). Made by [`choice!`](crate::choice).
pub trait Choice: Copy + Eq + 'static {
    /// The declared items, in variant order.
    const TYPE: &'static EnumType;
    /// Every variant, in item order.
    const ALL: &'static [Self];

    /// The item's FMI value, 1-based.
    fn value(self) -> i32;

    /// The variant of an FMI value; `None` outside `1..=n`.
    fn from_value(value: i32) -> Option<Self> {
        let index = usize::try_from(value).ok()?.checked_sub(1)?;
        Self::ALL.get(index).copied()
    }

    /// The item's name, as declared.
    fn name(self) -> &'static str {
        Self::TYPE.items[(self.value() - 1) as usize].0
    }
}

/// One variable of a named view: its name, store, value reference and, for a choice, its
/// items.
#[derive(Clone, Copy, Debug)]
pub struct Named {
    pub name: &'static str,
    pub store: Store,
    pub vr: u32,
    pub choice: Option<&'static EnumType>,
}

/// The Real variable `vr`.
#[inline(always)]
pub fn real(values: &Values, vr: u32) -> f64 {
    values.real[vr as usize]
}

#[inline(always)]
pub fn real_mut(values: &mut Values, vr: u32) -> &mut f64 {
    &mut values.real[vr as usize]
}

#[inline(always)]
pub fn integer(values: &Values, vr: u32) -> i32 {
    values.integer[vr as usize]
}

#[inline(always)]
pub fn integer_mut(values: &mut Values, vr: u32) -> &mut i32 {
    &mut values.integer[vr as usize]
}

#[inline(always)]
pub fn boolean(values: &Values, vr: u32) -> bool {
    values.boolean[vr as usize]
}

#[inline(always)]
pub fn boolean_mut(values: &mut Values, vr: u32) -> &mut bool {
    &mut values.boolean[vr as usize]
}

#[inline(always)]
pub fn string(values: &Values, vr: u32) -> &str {
    &values.string[vr as usize]
}

#[inline(always)]
pub fn string_mut(values: &mut Values, vr: u32) -> &mut String {
    &mut values.string[vr as usize]
}

/// The choice held in the Integer `vr`. The layer accepts only the values `1..=n` of a
/// choice (`fmi2SetInteger` refuses others, the start value is checked by
/// [`crate::check_declarations`]), so only a model called directly with a value set by
/// hand can hold another; that one reads as the first item.
#[inline(always)]
pub fn choice<E: Choice>(values: &Values, vr: u32) -> E {
    E::from_value(integer(values, vr)).unwrap_or(E::ALL[0])
}

/// The write side of a choice in a [`named_variables!`](crate::named_variables) write
/// view: `out.route().set(Route::Curve)`.
pub struct ChoiceMut<'a, E> {
    slot: &'a mut i32,
    choice: PhantomData<E>,
}

impl<'a, E: Choice> ChoiceMut<'a, E> {
    #[inline(always)]
    pub fn new(values: &'a mut Values, vr: u32) -> Self {
        ChoiceMut {
            slot: integer_mut(values, vr),
            choice: PhantomData,
        }
    }

    #[inline(always)]
    pub fn set(self, item: E) {
        *self.slot = item.value();
    }
}

/// Checks a named view against its model's declarations: every declared variable is
/// named exactly once, under its own name, with its store and value reference, and a
/// variable read as a choice is declared with that choice's items.
pub fn check(vars: &[Variable], named: &[Named]) -> Result<(), String> {
    for n in named {
        let Some(v) = vars.iter().find(|v| v.name == n.name) else {
            return Err(format!("{} is named but not declared", n.name));
        };
        if v.kind.store() != n.store || v.vr != n.vr {
            return Err(format!(
                "{} is named as {} {} but declared as {} {}",
                n.name,
                n.store.name(),
                n.vr,
                v.kind.store().name(),
                v.vr
            ));
        }
        let declared = match v.kind {
            Kind::Choice(e) => Some(e),
            _ => None,
        };
        if declared != n.choice {
            return Err(format!(
                "{}: declared with the items {:?}, named with {:?}",
                n.name,
                declared.map(|e| e.name),
                n.choice.map(|e| e.name)
            ));
        }
        if named.iter().filter(|m| m.name == n.name).count() > 1 {
            return Err(format!("{} is named twice", n.name));
        }
    }
    match vars
        .iter()
        .find(|v| !named.iter().any(|n| n.name == v.name))
    {
        Some(v) => Err(format!("{} is declared but not named", v.name)),
        None => Ok(()),
    }
}

/// Declares a choice once: the Rust enum the model compares, and the [`EnumType`] its
/// declarations use (items in variant order, item `k` of FMI value `k`).
///
/// ```
/// fmi2_export::choice! {
///     /// How the plant integrates its ODE.
///     pub enum Integrator as INTEGRATOR {
///         name: "Integrator",
///         description: "How the plant integrates its ODE over a communication step",
///         DormandPrince = "dormand_prince": "Dormand-Prince 5(4), error-controlled",
///         Rk4 = "rk4": "Classic RK4 in equal substeps",
///     }
/// }
/// use fmi2_export::named::Choice;
/// assert_eq!(Integrator::from_value(2), Some(Integrator::Rk4));
/// assert_eq!(INTEGRATOR.name_of(2), Some(Integrator::Rk4.name()));
/// ```
#[macro_export]
macro_rules! choice {
    (
        $(#[$meta:meta])*
        $vis:vis enum $enum:ident as $items:ident {
            name: $name:literal,
            description: $description:literal,
            $($variant:ident = $item:literal: $item_description:literal),+ $(,)?
        }
    ) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        $vis enum $enum {
            $($variant),+
        }

        #[doc = concat!("The items of [`", stringify!($enum), "`], as the declarations give them.")]
        $vis const $items: $crate::EnumType = $crate::EnumType {
            name: $name,
            description: $description,
            items: &[$(($item, $item_description)),+],
        };

        impl $crate::named::Choice for $enum {
            const TYPE: &'static $crate::EnumType = &$items;
            const ALL: &'static [Self] = &[$(Self::$variant),+];
            fn value(self) -> i32 {
                self as i32 + 1
            }
        }
    };
}

/// A model's variables by name: a read view `$view<'a>(&'a Values)` with one method per
/// variable returning its value, and a write view `$view_mut<'a>(&'a mut Values)` with
/// the same methods returning the place (`&mut f64`, …; a choice's
/// [`ChoiceMut`](crate::named::ChoiceMut)), from one list per store of `name = value
/// reference` (`name: Enum = value reference` for a choice). `$view::NAMED` lists them
/// for [`check`](crate::named::check).
#[macro_export]
macro_rules! named_variables {
    (
        $(#[$meta:meta])*
        $vis:vis struct $view:ident, $view_mut:ident {
            $(real { $($real:ident = $real_vr:expr),* $(,)? })?
            $(integer { $($integer:ident = $integer_vr:expr),* $(,)? })?
            $(choice { $($choice:ident: $choice_type:ty = $choice_vr:expr),* $(,)? })?
            $(boolean { $($boolean:ident = $boolean_vr:expr),* $(,)? })?
            $(string { $($string:ident = $string_vr:expr),* $(,)? })?
        }
    ) => {
        $(#[$meta])*
        #[derive(Clone, Copy)]
        $vis struct $view<'a>(pub &'a $crate::Values);

        #[doc = concat!("[`", stringify!($view), "`]'s variables as places to write.")]
        $vis struct $view_mut<'a>(pub &'a mut $crate::Values);

        #[allow(dead_code)]
        impl<'a> $view<'a> {
            /// Every variable of the view, for [`fmi2_export::named::check`].
            pub const NAMED: &'static [$crate::named::Named] = &[
                $($($crate::named::Named { name: stringify!($real), store: $crate::Store::Real, vr: $real_vr, choice: None },)*)?
                $($($crate::named::Named { name: stringify!($integer), store: $crate::Store::Integer, vr: $integer_vr, choice: None },)*)?
                $($($crate::named::Named { name: stringify!($choice), store: $crate::Store::Integer, vr: $choice_vr, choice: Some(<$choice_type as $crate::named::Choice>::TYPE) },)*)?
                $($($crate::named::Named { name: stringify!($boolean), store: $crate::Store::Boolean, vr: $boolean_vr, choice: None },)*)?
                $($($crate::named::Named { name: stringify!($string), store: $crate::Store::String, vr: $string_vr, choice: None },)*)?
            ];
            $($(
                #[inline(always)]
                pub fn $real(self) -> f64 {
                    $crate::named::real(self.0, $real_vr)
                }
            )*)?
            $($(
                #[inline(always)]
                pub fn $integer(self) -> i32 {
                    $crate::named::integer(self.0, $integer_vr)
                }
            )*)?
            $($(
                #[inline(always)]
                pub fn $choice(self) -> $choice_type {
                    $crate::named::choice(self.0, $choice_vr)
                }
            )*)?
            $($(
                #[inline(always)]
                pub fn $boolean(self) -> bool {
                    $crate::named::boolean(self.0, $boolean_vr)
                }
            )*)?
            $($(
                #[inline(always)]
                pub fn $string(self) -> &'a str {
                    $crate::named::string(self.0, $string_vr)
                }
            )*)?
        }

        #[allow(dead_code)]
        impl<'a> $view_mut<'a> {
            /// The values as they are now, to read.
            #[inline(always)]
            pub fn get(&self) -> $view<'_> {
                $view(self.0)
            }
            $($(
                #[inline(always)]
                pub fn $real(&mut self) -> &mut f64 {
                    $crate::named::real_mut(self.0, $real_vr)
                }
            )*)?
            $($(
                #[inline(always)]
                pub fn $integer(&mut self) -> &mut i32 {
                    $crate::named::integer_mut(self.0, $integer_vr)
                }
            )*)?
            $($(
                #[inline(always)]
                pub fn $choice(&mut self) -> $crate::named::ChoiceMut<'_, $choice_type> {
                    $crate::named::ChoiceMut::new(self.0, $choice_vr)
                }
            )*)?
            $($(
                #[inline(always)]
                pub fn $boolean(&mut self) -> &mut bool {
                    $crate::named::boolean_mut(self.0, $boolean_vr)
                }
            )*)?
            $($(
                #[inline(always)]
                pub fn $string(&mut self) -> &mut String {
                    $crate::named::string_mut(self.0, $string_vr)
                }
            )*)?
        }
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    crate::choice! {
        /// A choice for the tests.
        enum Colour as COLOURS {
            name: "Colour",
            description: "Colours",
            Red = "red": "Red",
            Green = "green": "Green",
        }
    }

    const VARIABLES: &[Variable] = &[
        Variable::input_real("speed", 0, 0.0, "Speed"),
        Variable::parameter_real("gain", 1, 2.0, "Gain"),
        Variable::parameter_choice("colour", 0, &COLOURS, 2, "Colour"),
        Variable::output_boolean("done", 0, "Done").initial_dependencies(&[]),
        Variable::parameter_string("file", 0, "a.csv", "File"),
    ];

    crate::named_variables! {
        /// The test model's variables.
        struct Vars, VarsMut {
            real {
                speed = 0,
                gain = 1,
            }
            choice {
                colour: Colour = 0,
            }
            boolean {
                done = 0,
            }
            string {
                file = 0,
            }
        }
    }

    #[test]
    fn a_view_reads_and_writes_each_variable_by_name() {
        let mut values = Values::from_start(VARIABLES);
        let v = Vars(&values);
        assert_eq!(
            (v.speed(), v.gain(), v.done(), v.file()),
            (0.0, 2.0, false, "a.csv")
        );
        assert_eq!(v.colour(), Colour::Green);
        let mut out = VarsMut(&mut values);
        *out.speed() = 1.5;
        *out.done() = true;
        out.colour().set(Colour::Red);
        out.file().push('x');
        assert_eq!(values.real, [1.5, 2.0]);
        assert_eq!(values.integer, [1]);
        assert_eq!(
            (values.boolean[0], values.string[0].as_str()),
            (true, "a.csvx")
        );
        check(VARIABLES, Vars::NAMED).unwrap();
    }

    #[test]
    fn a_choice_converts_its_values_and_names() {
        assert_eq!(Colour::from_value(1), Some(Colour::Red));
        assert_eq!(Colour::from_value(3), None);
        assert_eq!(Colour::from_value(0), None);
        assert_eq!(Colour::from_value(-1), None);
        assert_eq!((Colour::Green.value(), Colour::Green.name()), (2, "green"));
        assert_eq!(COLOURS.value_of("green"), Some(Colour::Green.value()));
        // A value the layer would refuse reads as the first item.
        let mut values = Values::from_start(VARIABLES);
        values.integer[0] = 7;
        assert_eq!(Vars(&values).colour(), Colour::Red);
    }

    #[test]
    fn check_names_each_disagreement_with_the_declarations() {
        let named = Vars::NAMED;
        let with = |i: usize, n: Named| {
            let mut v = named.to_vec();
            v[i] = n;
            check(VARIABLES, &v).unwrap_err()
        };
        let e = with(1, Named { vr: 0, ..named[1] });
        assert!(
            e.contains("gain is named as Real 0 but declared as Real 1"),
            "{e}"
        );
        let e = with(
            1,
            Named {
                name: "gian",
                ..named[1]
            },
        );
        assert!(e.contains("gian is named but not declared"), "{e}");
        let e = with(
            1,
            Named {
                store: Store::Integer,
                ..named[1]
            },
        );
        assert!(e.contains("gain is named as Integer 1"), "{e}");
        let e = with(
            2,
            Named {
                choice: None,
                ..named[2]
            },
        );
        assert!(e.contains("colour: declared with the items"), "{e}");
        let e = with(0, named[1]);
        assert!(e.contains("gain is named twice"), "{e}");
        let e = check(VARIABLES, &named[..4]).unwrap_err();
        assert!(e.contains("file is declared but not named"), "{e}");
    }
}
