//! The firmware's problems (`mcu/generated/problems.rs`) are the shipped configs
//! as the host reads them: the committed file is what
//! `bodyschema_tests::mcu_problems::generate` writes. `BODYSCHEMA_BLESS=1`
//! rewrites it instead (after a change of the configs or of the generator).

use bodyschema_tests::mcu_problems::generate;
use std::path::Path;

#[test]
fn the_firmwares_problems_are_generated_from_the_configs() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let generated = generate(&root.join("configs")).unwrap();
    let file = root.join("mcu/generated/problems.rs");
    if std::env::var_os("BODYSCHEMA_BLESS").is_some_and(|v| v == "1") {
        std::fs::write(&file, &generated).unwrap();
        return;
    }
    let committed = std::fs::read_to_string(&file).unwrap_or_default();
    assert!(
        committed == generated,
        "{} is not what the configs give: rewrite it with \
         `BODYSCHEMA_BLESS=1 cargo test -p bodyschema-tests --test integration mcu_problems`",
        file.display()
    );
}
