//! The shared rpath build script (`../rpath-build.rs`: libmujoco's folder in the rpath), with
//! the `sim` feature only: the robot runtime without it links no MuJoCo and builds on a
//! machine that has none.
#[path = "../rpath-build.rs"]
mod rpath;

fn main() {
    println!("cargo::rerun-if-env-changed=CARGO_FEATURE_SIM");
    if std::env::var_os("CARGO_FEATURE_SIM").is_some() {
        rpath::main();
    }
}
