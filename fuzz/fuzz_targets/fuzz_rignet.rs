//! Feeds arbitrary bytes to the RigNet rig text reader: it must return (Ok or
//! Err), never panic, and whatever it accepts must be a checked skeleton
//! (finite positions, the root and every parent naming a joint).
#![no_main]

use libfuzzer_sys::fuzz_target;
use reebrig::io::rignet::parse_rig_text;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(rig) = parse_rig_text(text, None) {
        let n = rig.len() as u32;
        assert!(rig.root() < n);
        assert!(rig.parents().iter().flatten().all(|&p| p < n));
        assert!(rig.positions().iter().flatten().all(|c| c.is_finite()));
    }
});
