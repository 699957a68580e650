//! The checkpoint reader: any bytes either fail with a typed error or read as a header and
//! records that belong to its grid and shard; the valid prefix reads back the same without a
//! torn line; and the index the commands use (byte offsets, records read back one at a time in
//! grid order) agrees with the in-memory reader: same records, or an error where it errs.
#![no_main]

use libfuzzer_sys::fuzz_target;
use prv_analysis::runs::{merge, parse, Loaded};
use prv_analysis::MapPoint;
use std::path::PathBuf;

fn scratch() -> PathBuf {
    std::env::temp_dir().join(format!("prv-fuzz-checkpoint-{}.jsonl", std::process::id()))
}

fuzz_target!(|data: &[u8]| {
    let parsed = parse::<MapPoint>("fuzz", data);
    let path = scratch();
    std::fs::write(&path, data).expect("scratch file");
    let indexed = merge::<MapPoint>(std::slice::from_ref(&path));
    let Ok(l) = parsed else {
        assert!(
            indexed.is_err(),
            "the index accepts what the reader refuses"
        );
        return;
    };
    assert!(l.valid_len as usize <= data.len());
    assert_eq!(l.torn, l.valid_len as usize != data.len());
    match &l.header {
        Some(h) => {
            for (i, r) in &l.records {
                assert_eq!(*i, r.index);
                assert!(r.index < h.points && h.shard.owns(r.index));
            }
        }
        None => assert!(l.records.is_empty()),
    }
    let again: Loaded<MapPoint> =
        parse("fuzz", &data[..l.valid_len as usize]).expect("the valid prefix reads back");
    assert_eq!(
        again,
        Loaded {
            torn: false,
            ..l.clone()
        }
    );
    if let Ok(ix) = indexed {
        let h = l.header.as_ref().expect("an index has a header");
        assert_eq!(ix.len(), h.points, "a merged index is complete");
        let back: Vec<MapPoint> = ix
            .records::<MapPoint>()
            .map(|r| r.expect("an indexed record reads back").result)
            .collect();
        let mem: Vec<MapPoint> = l.records.values().map(|r| r.result.clone()).collect();
        assert_eq!(back, mem, "the index and the reader disagree");
    }
});
