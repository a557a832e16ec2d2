fn main() {
    println!("cargo:rerun-if-changed=src/fmi2/logger_shim.c");
    let mut shim = cc::Build::new();
    shim.file("src/fmi2/logger_shim.c");
    // msvcrt's vsnprintf returns -1 on truncation instead of the needed length (C99),
    // which the shim relies on to size long messages: MinGW's own C99 printf instead.
    if std::env::var("CARGO_CFG_TARGET_OS").as_deref() == Ok("windows")
        && std::env::var("CARGO_CFG_TARGET_ENV").as_deref() == Ok("gnu")
    {
        shim.define("__USE_MINGW_ANSI_STDIO", "1");
    }
    shim.compile("fmi2_logger_shim");
}
