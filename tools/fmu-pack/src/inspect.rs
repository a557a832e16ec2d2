//! What a binary of each platform must be, read from the file itself (with the `object`
//! crate) rather than trusted from the build: packaging refuses a binary that fails these
//! checks, and the platform tests run them on the shipped FMUs, where nothing can load a
//! Mach-O file and a glibc that is too new on the build machine would go unnoticed.

use object::read::elf::{ElfFile64, FileHeader};
use object::read::macho::{FatArch, MachOFatFile32};
use object::{NameOrOrdinal, Object};

/// The FMI 2.0 functions a co-simulation binary exports (fmi2Functions.h: the common
/// ones and those of co-simulation), written out from the standard rather than taken
/// from the export macro, so a function the macro forgot is caught.
pub const FMI2_CS_FUNCTIONS: [&str; 34] = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];

/// The FMI 3.0 functions (fmi3Functions.h of v3.0.2, every `#define fmi3...`), written
/// out from the standard: each of our binaries exports all of them beside the FMI 2.0
/// ones, those of capabilities we lack answering fmi3Error.
pub const FMI3_FUNCTIONS: [&str; 75] = [
    "fmi3ActivateModelPartition",
    "fmi3CompletedIntegratorStep",
    "fmi3DeserializeFMUState",
    "fmi3DoStep",
    "fmi3EnterConfigurationMode",
    "fmi3EnterContinuousTimeMode",
    "fmi3EnterEventMode",
    "fmi3EnterInitializationMode",
    "fmi3EnterStepMode",
    "fmi3EvaluateDiscreteStates",
    "fmi3ExitConfigurationMode",
    "fmi3ExitInitializationMode",
    "fmi3FreeFMUState",
    "fmi3FreeInstance",
    "fmi3GetAdjointDerivative",
    "fmi3GetBinary",
    "fmi3GetBoolean",
    "fmi3GetClock",
    "fmi3GetContinuousStateDerivatives",
    "fmi3GetContinuousStates",
    "fmi3GetDirectionalDerivative",
    "fmi3GetEventIndicators",
    "fmi3GetFMUState",
    "fmi3GetFloat32",
    "fmi3GetFloat64",
    "fmi3GetInt16",
    "fmi3GetInt32",
    "fmi3GetInt64",
    "fmi3GetInt8",
    "fmi3GetIntervalDecimal",
    "fmi3GetIntervalFraction",
    "fmi3GetNominalsOfContinuousStates",
    "fmi3GetNumberOfContinuousStates",
    "fmi3GetNumberOfEventIndicators",
    "fmi3GetNumberOfVariableDependencies",
    "fmi3GetOutputDerivatives",
    "fmi3GetShiftDecimal",
    "fmi3GetShiftFraction",
    "fmi3GetString",
    "fmi3GetUInt16",
    "fmi3GetUInt32",
    "fmi3GetUInt64",
    "fmi3GetUInt8",
    "fmi3GetVariableDependencies",
    "fmi3GetVersion",
    "fmi3InstantiateCoSimulation",
    "fmi3InstantiateModelExchange",
    "fmi3InstantiateScheduledExecution",
    "fmi3Reset",
    "fmi3SerializeFMUState",
    "fmi3SerializedFMUStateSize",
    "fmi3SetBinary",
    "fmi3SetBoolean",
    "fmi3SetClock",
    "fmi3SetContinuousStates",
    "fmi3SetDebugLogging",
    "fmi3SetFMUState",
    "fmi3SetFloat32",
    "fmi3SetFloat64",
    "fmi3SetInt16",
    "fmi3SetInt32",
    "fmi3SetInt64",
    "fmi3SetInt8",
    "fmi3SetIntervalDecimal",
    "fmi3SetIntervalFraction",
    "fmi3SetShiftDecimal",
    "fmi3SetShiftFraction",
    "fmi3SetString",
    "fmi3SetTime",
    "fmi3SetUInt16",
    "fmi3SetUInt32",
    "fmi3SetUInt64",
    "fmi3SetUInt8",
    "fmi3Terminate",
    "fmi3UpdateDiscreteStates",
];

/// The oldest glibc the linux64 binary supports: manylinux2014's, so RHEL 7 and every
/// later distribution load it.
pub const MAX_GLIBC: (u32, u32) = (2, 17);

/// The macOS the darwin64 binary asks for; packaging passes it as MACOSX_DEPLOYMENT_TARGET.
pub const MACOS_MINIMUM: &str = "11.0";

/// DLLs that ship with every Windows 10 and later, the only ones a win64 binary may
/// import: anything else (libgcc_s_seh-1.dll, libwinpthread-1.dll, a VC runtime) would
/// have to travel with the FMU. The api-ms-win-* names are API sets that Windows itself
/// resolves.
pub const WINDOWS_SYSTEM_DLLS: &[&str] = &[
    "kernel32.dll",
    "ntdll.dll",
    "msvcrt.dll",
    "userenv.dll",
    "ws2_32.dll",
    "advapi32.dll",
    "bcrypt.dll",
    "bcryptprimitives.dll",
    "api-ms-win-core-synch-l1-2-0.dll",
];

/// What was read from a binary that passed its platform's checks, for the packaging log.
pub fn check(platform: &str, bytes: &[u8]) -> Result<String, String> {
    match platform {
        "linux64" => check_linux64(bytes).map(|(major, minor)| {
            format!("ELF x86-64, highest symbol version GLIBC_{major}.{minor}")
        }),
        "win64" => {
            check_win64(bytes).map(|dlls| format!("PE32+ x86-64, imports {}", dlls.join(", ")))
        }
        "aarch64-linux" => check_linux(bytes, object::elf::EM_AARCH64).map(|(major, minor)| {
            format!("ELF aarch64, highest symbol version GLIBC_{major}.{minor}")
        }),
        "x86_64-linux" => check("linux64", bytes),
        "x86_64-windows" => check("win64", bytes),
        "x86_64-darwin" | "aarch64-darwin" => {
            let arch = if platform == "x86_64-darwin" {
                "x86_64"
            } else {
                "arm64"
            };
            check_darwin_thin(bytes, arch)
                .map(|minos| format!("thin Mach-O {arch} (minimum macOS {minos})"))
        }
        "darwin64" => check_darwin64(bytes).map(|slices| {
            format!(
                "universal Mach-O: {}",
                slices
                    .iter()
                    .map(|(a, v)| format!("{a} (minimum macOS {v})"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        }),
        other => Err(format!("no checks for platform {other}")),
    }
}

/// The FMI 2.0 and 3.0 functions not in `exports` (each name after `prefix`).
fn missing_functions(exports: &[String], prefix: &str) -> Vec<&'static str> {
    FMI2_CS_FUNCTIONS
        .iter()
        .chain(FMI3_FUNCTIONS.iter())
        .copied()
        .filter(|f| !exports.iter().any(|e| e.strip_prefix(prefix) == Some(f)))
        .collect()
}

fn export_names(file: &object::File) -> Result<Vec<String>, String> {
    let exports = file.exports().map_err(|e| format!("export table: {e}"))?;
    let mut names = Vec::new();
    for export in exports {
        let export = export.map_err(|e| format!("export table: {e}"))?;
        if let NameOrOrdinal::Name(n) = export.name() {
            names.push(String::from_utf8_lossy(n).into_owned());
        }
    }
    Ok(names)
}

/// The highest GLIBC_x.y version any dynamic symbol needs; an error names the symbols
/// above [`MAX_GLIBC`] and any FMI function not exported.
pub fn check_linux64(bytes: &[u8]) -> Result<(u32, u32), String> {
    check_linux(bytes, object::elf::EM_X86_64)
}

/// [`check_linux64`] for an ELF file of machine `machine` (EM_X86_64, EM_AARCH64).
pub fn check_linux(bytes: &[u8], machine: object::elf::Machine) -> Result<(u32, u32), String> {
    let elf = ElfFile64::<object::Endianness>::parse(bytes)
        .map_err(|e| format!("not a 64-bit ELF file: {e}"))?;
    let endian = elf.endian();
    if elf.elf_header().e_machine(endian) != machine {
        let name = if machine == object::elf::EM_AARCH64 {
            "aarch64"
        } else {
            "x86-64"
        };
        return Err(format!("not an {name} ELF file"));
    }
    let versions = elf
        .elf_section_table()
        .versions(endian, bytes)
        .map_err(|e| format!("symbol versions: {e}"))?;
    let symbols = elf.elf_dynamic_symbol_table();
    let mut highest = (0, 0);
    let mut too_new = Vec::new();
    let mut exported = Vec::new();
    for (index, symbol) in symbols.enumerate() {
        let name = String::from_utf8_lossy(
            symbols
                .symbol_name(endian, symbol)
                .map_err(|e| e.to_string())?,
        )
        .into_owned();
        use object::read::elf::Sym;
        if symbol.st_shndx(endian) != object::elf::SHN_UNDEF {
            exported.push(name.clone());
        }
        let Some(versions) = &versions else { continue };
        let Some(version) = versions
            .version(versions.version_index(endian, index).index())
            .map_err(|e| e.to_string())?
        else {
            continue;
        };
        let version = String::from_utf8_lossy(version.name());
        let Some(number) = version.strip_prefix("GLIBC_") else {
            continue;
        };
        let mut parts = number
            .split('.')
            .map(|p| p.parse::<u32>().unwrap_or(u32::MAX));
        let v = (parts.next().unwrap_or(0), parts.next().unwrap_or(0));
        highest = highest.max(v);
        if v > MAX_GLIBC {
            too_new.push(format!("{name}@{version}"));
        }
    }
    let missing = missing_functions(&exported, "");
    if !missing.is_empty() {
        return Err(format!("does not export {}", missing.join(", ")));
    }
    if !too_new.is_empty() {
        too_new.sort();
        too_new.dedup();
        return Err(format!(
            "needs glibc newer than {}.{}: {}",
            MAX_GLIBC.0,
            MAX_GLIBC.1,
            too_new.join(", ")
        ));
    }
    Ok(highest)
}

/// The DLLs a PE32+ x86-64 binary imports, each one of [`WINDOWS_SYSTEM_DLLS`]; an error
/// names any other DLL and any FMI function not exported.
pub fn check_win64(bytes: &[u8]) -> Result<Vec<String>, String> {
    let file = object::File::parse(bytes).map_err(|e| format!("not an object file: {e}"))?;
    if !matches!(file, object::File::Pe64(_)) || file.architecture() != object::Architecture::X86_64
    {
        return Err(format!(
            "not a PE32+ x86-64 file ({:?} {:?})",
            file.format(),
            file.architecture()
        ));
    }
    let missing = missing_functions(&export_names(&file)?, "");
    if !missing.is_empty() {
        return Err(format!("does not export {}", missing.join(", ")));
    }
    let mut dlls: Vec<String> = Vec::new();
    for import in file.imports().map_err(|e| format!("import table: {e}"))? {
        let library =
            String::from_utf8_lossy(import.map_err(|e| format!("import table: {e}"))?.library())
                .into_owned();
        if !dlls.contains(&library) {
            dlls.push(library);
        }
    }
    let foreign: Vec<&String> = dlls
        .iter()
        .filter(|d| !WINDOWS_SYSTEM_DLLS.contains(&d.to_ascii_lowercase().as_str()))
        .collect();
    if !foreign.is_empty() {
        return Err(format!(
            "imports DLLs that are not part of Windows: {}",
            foreign
                .iter()
                .map(|d| d.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    dlls.sort_by_key(|d| d.to_ascii_lowercase());
    Ok(dlls)
}

/// Each slice of a universal Mach-O file with its minimum macOS: both x86_64 and arm64
/// present, each exporting every FMI function and asking for [`MACOS_MINIMUM`].
pub fn check_darwin64(bytes: &[u8]) -> Result<Vec<(String, String)>, String> {
    let fat =
        MachOFatFile32::parse(bytes).map_err(|e| format!("not a universal Mach-O file: {e}"))?;
    let mut slices = Vec::new();
    for arch in fat.arches() {
        let data = arch.data(bytes).map_err(|e| format!("slice: {e}"))?;
        let name = match arch.architecture() {
            object::Architecture::X86_64 => "x86_64",
            object::Architecture::Aarch64 => "arm64",
            other => return Err(format!("unexpected slice {other:?}")),
        };
        let minos = check_macho(data, name)?;
        slices.push((name.to_owned(), minos));
    }
    for needed in ["x86_64", "arm64"] {
        if !slices.iter().any(|(a, _)| a == needed) {
            return Err(format!("no {needed} slice"));
        }
    }
    Ok(slices)
}

/// One Mach-O 64 slice of architecture `name` ("x86_64", "arm64"): every FMI function
/// exported, [`MACOS_MINIMUM`] asked for; the minimum macOS it asks.
fn check_macho(data: &[u8], name: &str) -> Result<String, String> {
    let file = object::File::parse(data).map_err(|e| format!("{name} slice: {e}"))?;
    let missing = missing_functions(&export_names(&file)?, "_");
    if !missing.is_empty() {
        return Err(format!(
            "{name} slice does not export {}",
            missing.join(", ")
        ));
    }
    let object::File::MachO64(macho) = &file else {
        return Err(format!("{name} slice is not 64-bit Mach-O"));
    };
    let (build, _) = macho
        .build_version()
        .map_err(|e| format!("{name} slice: {e}"))?
        .ok_or_else(|| format!("{name} slice has no LC_BUILD_VERSION"))?;
    let minos = build.minos.get(macho.endian());
    let minos = format!("{}.{}", minos.major(), minos.minor());
    if minos != MACOS_MINIMUM {
        return Err(format!(
            "{name} slice asks for macOS {minos}, not {MACOS_MINIMUM}"
        ));
    }
    Ok(minos)
}

/// A thin Mach-O 64 file for FMI 3.0's `x86_64-darwin` (`arch` "x86_64") or
/// `aarch64-darwin` ("arm64") folder: of that architecture only, checked as each slice of
/// the universal file is.
pub fn check_darwin_thin(bytes: &[u8], arch: &str) -> Result<String, String> {
    let file = object::File::parse(bytes).map_err(|e| format!("not a Mach-O file: {e}"))?;
    let found = match file.architecture() {
        object::Architecture::X86_64 => "x86_64",
        object::Architecture::Aarch64 => "arm64",
        other => return Err(format!("unexpected architecture {other:?}")),
    };
    if !matches!(file, object::File::MachO64(_)) || found != arch {
        return Err(format!(
            "not a thin {arch} Mach-O file ({:?} {found})",
            file.format()
        ));
    }
    check_macho(bytes, arch)
}
