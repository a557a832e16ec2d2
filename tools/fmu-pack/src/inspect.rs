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

fn missing_functions(exports: &[String], prefix: &str) -> Vec<&'static str> {
    FMI2_CS_FUNCTIONS
        .iter()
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
    let elf = ElfFile64::<object::Endianness>::parse(bytes)
        .map_err(|e| format!("not a 64-bit ELF file: {e}"))?;
    let endian = elf.endian();
    if elf.elf_header().e_machine(endian) != object::elf::EM_X86_64 {
        return Err("not an x86-64 ELF file".into());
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
        slices.push((name.to_owned(), minos));
    }
    for needed in ["x86_64", "arm64"] {
        if !slices.iter().any(|(a, _)| a == needed) {
            return Err(format!("no {needed} slice"));
        }
    }
    Ok(slices)
}
