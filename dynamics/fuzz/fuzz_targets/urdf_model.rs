//! Coverage-guided fuzzing of model construction: arbitrary bytes, and (through the seed corpus in
//! `seeds/`, the conformance URDFs) mutated real URDFs. A built model must also survive RNEA, CRBA
//! and ABA at its neutral configuration. Run from `dynamics/fuzz`:
//! `RUSTC_BOOTSTRAP=1 cargo fuzz run urdf_model seeds -- -max_total_time=120`.
#![no_main]

use dynamics::{BuildOptions, Data, Model};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    for floating_base in [false, true] {
        if let Ok(model) = Model::from_urdf_str(&text, BuildOptions { floating_base }) {
            if model.nv > 2000 {
                continue;
            }
            let mut d = Data::new(&model);
            let q = dynamics::neutral(&model);
            let v = vec![0.0; model.nv];
            let _ = dynamics::rnea(&model, &mut d, q.as_slice(), &v, &v, None);
            let _ = dynamics::crba(&model, &mut d, q.as_slice());
            let _ = dynamics::aba(&model, &mut d, q.as_slice(), &v, &v, None);
        }
    }
});
