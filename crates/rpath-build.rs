//! Build script shared by every crate with binaries or tests that link MuJoCo (named by `build =`
//! in their Cargo.toml; cargo passes link args only to the package's own targets). Lets binaries, tests and doctests find libmujoco without LD_LIBRARY_PATH: the folder that
//! `scripts/setup.sh` fills (and `.cargo/config.toml` names) goes into the rpath.
pub fn main() {
    println!("cargo::rerun-if-env-changed=MUJOCO_DYNAMIC_LINK_DIR");
    match std::env::var("MUJOCO_DYNAMIC_LINK_DIR") {
        Ok(dir) => {
            let lib = std::path::Path::new(&dir).join("libmujoco.so");
            if !lib.exists() {
                panic!(
                    "{} is missing: run `make setup` (scripts/setup.sh) from the repository root first",
                    lib.display()
                );
            }
            println!("cargo::rustc-link-arg=-Wl,-rpath,{dir}");
        }
        Err(_) => panic!(
            "MUJOCO_DYNAMIC_LINK_DIR is not set: build from the repository root (its .cargo/config.toml sets it) after `make setup`"
        ),
    }
}
