//! The registry of the FMUs the workspace ships: each model type with the Cargo package
//! of its cdylib (`fmu-model/fmus/<dir>`) and that library's name. fmu-pack builds and
//! packs what is listed here, the tests hold every listed FMU to the same rules, the
//! benchmarks time each one and the experiments' direct system calls them in-process, so
//! a fifth FMU is its model file, its one-line cdylib crate and one line in
//! [`shipped_models!`].
//!
//! Code that needs each model's type calls [`every_fmu`] or [`with_fmu`] with a
//! [`ModelVisitor`]; code that needs the types as names (an enum with a variant per model)
//! expands [`shipped_models!`] itself.

use fmi2_export::Model;

/// One shipped FMU: what is known of it without its model type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ShippedFmu {
    /// modelIdentifier (`Model::INFO.identifier`): `dist/<identifier>.fmu`.
    pub identifier: &'static str,
    /// The Cargo package that builds its cdylib.
    pub package: &'static str,
    /// The cdylib's library name: `lib<name>.so`, `<name>.dll`, `lib<name>.dylib`.
    pub lib_name: &'static str,
}

impl ShippedFmu {
    /// The file name of this host's build of the cdylib (`target/release/<it>`).
    pub fn host_library(&self) -> String {
        use std::env::consts::{DLL_PREFIX, DLL_SUFFIX};
        format!("{DLL_PREFIX}{}{DLL_SUFFIX}", self.lib_name)
    }
}

/// Something done with a shipped model's type: [`every_fmu`] and [`with_fmu`] call
/// `apply::<M>` with the registry's entry for `M`.
pub trait ModelVisitor {
    type Output;
    fn apply<M: Model>(&mut self, fmu: &ShippedFmu) -> Self::Output;
}

/// The registry itself: expands `$callback! { Name: path::to::Model => "package",
/// "lib_name"; ... }`, one line per shipped FMU, in the order fmu-pack builds and
/// reports them. `Name` is the model's type name, for code that makes an enum of them.
#[macro_export]
macro_rules! shipped_models {
    ($callback:ident) => {
        $callback! {
            TrackedRobot: $crate::TrackedRobot
                => "tracked-robot-fmu", "tracked_robot_fmu";
            FnnPidController: $crate::FnnPidController
                => "fnn-pid-controller-fmu", "fnn_pid_controller_fmu";
            Terrain: $crate::Terrain
                => "terrain-fmu", "terrain_fmu";
            Sensors: $crate::Sensors
                => "sensors-fmu", "sensors_fmu";
        }
    };
}

macro_rules! registry_functions {
    ($($name:ident: $model:path => $package:literal, $lib:literal;)*) => {
        /// Every shipped FMU, in the registry's order.
        pub fn fmus() -> Vec<ShippedFmu> {
            vec![$(ShippedFmu {
                identifier: <$model as Model>::INFO.identifier,
                package: $package,
                lib_name: $lib,
            }),*]
        }

        /// The registry's entry of model `M`, `None` when `M` is not shipped.
        pub fn entry<M: Model>() -> Option<ShippedFmu> {
            fmus().into_iter().find(|f| f.identifier == M::INFO.identifier)
        }

        /// `visitor` applied to every shipped model, in the registry's order.
        pub fn every_fmu<V: ModelVisitor>(visitor: &mut V) -> Vec<V::Output> {
            let mut fmus = fmus().into_iter();
            let mut next = || fmus.next().expect("one entry per model");
            vec![$(visitor.apply::<$model>(&next())),*]
        }

        /// `visitor` applied to the shipped model whose modelIdentifier is `identifier`;
        /// `None` when no shipped FMU has it.
        pub fn with_fmu<V: ModelVisitor>(identifier: &str, visitor: &mut V) -> Option<V::Output> {
            let fmu = fmus().into_iter().find(|f| f.identifier == identifier)?;
            $(if fmu.identifier == <$model as Model>::INFO.identifier {
                return Some(visitor.apply::<$model>(&fmu));
            })*
            unreachable!("fmus() lists the same models")
        }
    };
}

shipped_models!(registry_functions);

#[cfg(test)]
mod tests {
    use super::*;

    struct Identifier;
    impl ModelVisitor for Identifier {
        type Output = &'static str;
        fn apply<M: Model>(&mut self, fmu: &ShippedFmu) -> &'static str {
            assert_eq!(fmu.identifier, M::INFO.identifier);
            M::INFO.identifier
        }
    }

    #[test]
    fn every_entry_is_its_own_model_once() {
        let names = every_fmu(&mut Identifier);
        assert_eq!(names.len(), fmus().len());
        for fmu in fmus() {
            assert_eq!(
                with_fmu(fmu.identifier, &mut Identifier),
                Some(fmu.identifier)
            );
            let same = names.iter().filter(|&&n| n == fmu.identifier).count();
            assert_eq!(same, 1, "{} is listed {same} times", fmu.identifier);
        }
        assert_eq!(with_fmu("NoSuchModel", &mut Identifier), None);
    }

    /// Each cdylib crate of `fmu-model/fmus/` is in the registry with its package and
    /// library name, and each entry has its crate: none is built without being shipped.
    #[test]
    fn the_registry_and_the_cdylib_crates_agree() {
        let fmus_dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../fmus");
        let mut crates = Vec::new();
        for entry in std::fs::read_dir(&fmus_dir).unwrap() {
            let manifest = std::fs::read_to_string(entry.unwrap().path().join("Cargo.toml"));
            let Ok(manifest) = manifest else { continue };
            let names: Vec<&str> = manifest
                .lines()
                .filter_map(|l| l.strip_prefix("name = \""))
                .filter_map(|l| l.strip_suffix('"'))
                .collect();
            assert_eq!(names.len(), 2, "[package] and [lib] names: {manifest}");
            crates.push((names[0].to_owned(), names[1].to_owned()));
        }
        let mut listed: Vec<(String, String)> = fmus()
            .iter()
            .map(|f| (f.package.to_owned(), f.lib_name.to_owned()))
            .collect();
        crates.sort();
        listed.sort();
        assert_eq!(crates, listed);
    }
}
