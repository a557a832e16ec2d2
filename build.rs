fn main() {
    println!("cargo:rerun-if-changed=src/fmi2/logger_shim.c");
    cc::Build::new().file("src/fmi2/logger_shim.c").compile("fmi2_logger_shim");
}
