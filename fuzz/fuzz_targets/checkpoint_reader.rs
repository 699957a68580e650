//! The checkpoint reader: any bytes either fail with a typed error or read as a header and
//! records that belong to its grid and shard; the valid prefix reads back the same without a
//! torn line.
#![no_main]

use libfuzzer_sys::fuzz_target;
use prv_analysis::checkpoint::{parse, Loaded};
use prv_analysis::MapPoint;

fuzz_target!(|data: &[u8]| {
    let Ok(l) = parse::<MapPoint>("fuzz", data) else {
        return;
    };
    assert!(l.valid_len as usize <= data.len());
    assert_eq!(l.torn, l.valid_len as usize != data.len());
    if let Some(h) = &l.header {
        for (i, r) in &l.records {
            assert_eq!(*i, r.index);
            assert!(r.index < h.points && h.shard.owns(r.index));
        }
    } else {
        assert!(l.records.is_empty());
    }
    let again: Loaded<MapPoint> =
        parse("fuzz", &data[..l.valid_len as usize]).expect("the valid prefix reads back");
    assert!(!again.torn);
    assert_eq!(again, l_without_torn(&l));
});

fn l_without_torn(l: &Loaded<MapPoint>) -> Loaded<MapPoint> {
    Loaded {
        torn: false,
        ..l.clone()
    }
}
