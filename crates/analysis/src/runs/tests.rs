//! The round trips of the checkpoint format, its reader, writer, schedulers and merge.

use super::format::tagged;
use super::*;
use serde::de::DeserializeOwned;
use serde_json::json;
use std::path::PathBuf;
use std::time::Instant;

fn header(points: usize, shard: Shard) -> Header {
    Header::new(
        "test",
        "t",
        points,
        json!({"q": {"min": 1.0, "max": 2.0, "n": 2}}),
        json!({"t_run": 10.0}),
        shard,
    )
}

fn file_with(h: &Header, records: &[(usize, f64)]) -> String {
    let mut s = tagged("header", serde_json::to_value(h).unwrap()).to_string() + "\n";
    for &(i, x) in records {
        let r = PointRecord {
            version: VERSION,
            index: i,
            indices: vec![i],
            params: json!({"q": i}),
            result: x,
        };
        s += &(tagged("point", serde_json::to_value(&r).unwrap()).to_string() + "\n");
    }
    s
}

#[test]
fn reads_records_and_discards_a_torn_last_line() {
    let h = header(4, Shard::WHOLE);
    let full = file_with(&h, &[(0, 0.5), (2, 1.0 / 3.0), (1, -2.0)]);
    let l: Loaded<f64> = parse("f", full.as_bytes()).unwrap();
    assert_eq!(l.header.as_ref(), Some(&h));
    assert_eq!(l.records.keys().copied().collect::<Vec<_>>(), vec![0, 1, 2]);
    assert_eq!(l.records[&2].result, 1.0 / 3.0, "exact round trip");
    assert!(!l.torn);
    assert_eq!(l.valid_len, full.len() as u64);
    // cut anywhere inside the last record: it is discarded, the rest kept
    let last_start = full[..full.len() - 1].rfind('\n').unwrap() + 1;
    for cut in last_start + 1..full.len() {
        let l: Loaded<f64> = parse("f", &full.as_bytes()[..cut]).unwrap();
        assert!(l.torn, "cut at {cut}");
        assert_eq!(l.records.len(), 2);
        assert_eq!(l.valid_len, last_start as u64);
    }
    // a torn header: nothing valid
    let l: Loaded<f64> = parse("f", &full.as_bytes()[..10]).unwrap();
    assert!(l.header.is_none() && l.torn && l.valid_len == 0);
}

#[test]
fn rejects_duplicates_corruption_and_foreign_points() {
    let h = header(4, Shard::WHOLE);
    let dup = file_with(&h, &[(0, 0.5), (0, 0.5), (1, 1.0)]);
    assert!(matches!(
        parse::<f64>("f", dup.as_bytes()),
        Err(CheckpointError::Duplicate {
            index: 0,
            line: 3,
            ..
        })
    ));
    let mut bad = file_with(&h, &[(0, 0.5)]);
    bad += "{not json\n";
    bad += file_with(&h, &[(1, 1.0)]).lines().nth(1).unwrap();
    bad += "\n";
    assert!(matches!(
        parse::<f64>("f", bad.as_bytes()),
        Err(CheckpointError::Corrupt { line: 3, .. })
    ));
    let out = file_with(&h, &[(7, 0.5)]);
    assert!(matches!(
        parse::<f64>("f", out.as_bytes()),
        Err(CheckpointError::ForeignPoint { index: 7, .. })
    ));
    let s = file_with(&header(4, Shard { k: 2, n: 3 }), &[(1, 0.5), (2, 0.5)]);
    assert!(matches!(
        parse::<f64>("f", s.as_bytes()),
        Err(CheckpointError::ForeignPoint { index: 2, .. })
    ));
    let headless = file_with(&h, &[(0, 0.5)]);
    let headless = headless.split_once('\n').unwrap().1;
    assert!(matches!(
        parse::<f64>("f", headless.as_bytes()),
        Err(CheckpointError::MissingHeader { .. })
    ));
}

/// A checkpoint file `c.jsonl` in a folder of its own, removed when the value is dropped.
struct TmpFile {
    _dir: tempfile::TempDir,
    path: PathBuf,
}

impl std::ops::Deref for TmpFile {
    type Target = PathBuf;
    fn deref(&self) -> &PathBuf {
        &self.path
    }
}

impl AsRef<std::path::Path> for TmpFile {
    fn as_ref(&self) -> &std::path::Path {
        &self.path
    }
}

fn tmp(name: &str) -> TmpFile {
    let dir = tempfile::Builder::new()
        .prefix(&format!("prv-ckpt-{name}-"))
        .tempdir()
        .unwrap();
    let path = dir.path().join("c.jsonl");
    TmpFile { _dir: dir, path }
}

#[test]
fn resume_checks_the_header_and_cuts_a_torn_line() {
    let p = tmp("resume");
    let h = header(4, Shard::WHOLE);
    let mut text = file_with(&h, &[(0, 0.5), (1, 1.5)]);
    text += "{\"record\":\"point\",\"ver";
    std::fs::write(&p, &text).unwrap();
    // a different grid, option or version is a typed error naming the field
    let mut other = h.clone();
    other.grid = json!({"q": {"min": 1.0, "max": 3.0, "n": 2}});
    match Writer::resume::<f64>(&p, &other) {
        Err(CheckpointError::Mismatch { field, .. }) => assert_eq!(field, "grid.q.max"),
        e => panic!("{e:?}"),
    }
    let mut other = h.clone();
    other.options = json!({"t_run": 20.0});
    match Writer::resume::<f64>(&p, &other) {
        Err(CheckpointError::Mismatch { field, .. }) => assert_eq!(field, "options.t_run"),
        e => panic!("{e:?}"),
    }
    let mut other = h.clone();
    other.version = VERSION + 1;
    match Writer::resume::<f64>(&p, &other) {
        Err(CheckpointError::Mismatch { field, .. }) => assert_eq!(field, "version"),
        e => panic!("{e:?}"),
    }
    let (w, done) = Writer::resume::<f64>(&p, &h).unwrap();
    assert_eq!(done.len(), 2);
    w.append(&PointRecord {
        version: VERSION,
        index: 3,
        indices: vec![3],
        params: json!({}),
        result: 2.5,
    })
    .unwrap();
    drop(w);
    let l: Loaded<f64> = read(&p).unwrap();
    assert!(!l.torn);
    assert_eq!(l.records.keys().copied().collect::<Vec<_>>(), vec![0, 1, 3]);
}

fn all<T: DeserializeOwned>(ix: &Index) -> Vec<PointRecord<T>> {
    ix.records::<T>().collect::<Result<_, _>>().unwrap()
}

#[test]
fn run_grid_is_resumable_and_merges_shards() {
    let point = |i: usize| GridPoint {
        index: i,
        indices: vec![i],
        params: json!({"x": i}),
    };
    let f = |p: &GridPoint| {
        if p.index == 4 {
            f64::NAN
        } else {
            p.index as f64 * 0.1
        }
    };
    let un = |_: &GridPoint, _: String| -1.0;
    let files: Vec<TmpFile> = (1..=3).map(|k| tmp(&format!("shard{k}"))).collect();
    let mut paths = Vec::new();
    for (p, k) in files.iter().zip(1..=3) {
        let h = header(10, Shard { k, n: 3 });
        let ctl = RunControl {
            path: p.to_path_buf(),
            resume: false,
            deadline: None,
        };
        let out = run_grid(&h, &ctl, point, f, un, &crate::NoProgress).unwrap();
        let Outcome::Complete(ix) = out else { panic!() };
        let recs = all::<f64>(&ix);
        assert_eq!(recs.len(), (k - 1..10).step_by(3).count());
        assert!(recs.iter().all(|r| r.index % 3 == k - 1));
        assert!(
            recs.windows(2).all(|w| w[0].index < w[1].index),
            "index order"
        );
        paths.push(p.to_path_buf());
    }
    let ix = merge::<f64>(&paths).unwrap();
    assert_eq!(ix.header.shard, Shard::WHOLE);
    let recs = all::<f64>(&ix);
    assert_eq!(
        recs.iter().map(|r| r.index).collect::<Vec<_>>(),
        (0..10).collect::<Vec<_>>()
    );
    assert_eq!(recs[4].result, -1.0, "NaN is replaced, not written");
    assert_eq!(recs[7].result, 7.0 * 0.1);
    // a missing shard, a repeated shard, a mismatched grid
    assert!(matches!(
        merge::<f64>(&paths[..2]),
        Err(CheckpointError::Incomplete { .. })
    ));
    let rep = vec![paths[0].clone(), paths[0].clone(), paths[1].clone()];
    assert!(matches!(
        merge::<f64>(&rep),
        Err(CheckpointError::Incomplete { .. })
    ));
    let odd = tmp("odd");
    let mut h2 = header(10, Shard { k: 3, n: 3 });
    h2.options = json!({"t_run": 11.0});
    std::fs::write(&odd, file_with(&h2, &[])).unwrap();
    match merge::<f64>(&[paths[0].clone(), paths[1].clone(), odd.to_path_buf()]) {
        Err(CheckpointError::Mismatch { field, .. }) => assert_eq!(field, "options.t_run"),
        e => panic!("{e:?}"),
    }
    // a record changed after indexing is an error when read, not a wrong record
    let ix = merge::<f64>(&paths).unwrap();
    let text = std::fs::read_to_string(&paths[0]).unwrap();
    std::fs::write(&paths[0], text.replacen("\"index\":0", "\"index\":9", 1)).unwrap();
    assert!(matches!(
        ix.records::<f64>().next(),
        Some(Err(CheckpointError::Corrupt { .. }))
    ));
    // a deadline in the past stops before any point; resuming completes
    let p = tmp("deadline");
    let h = header(10, Shard::WHOLE);
    let mut ctl = RunControl {
        path: p.to_path_buf(),
        resume: true,
        deadline: Some(Instant::now()),
    };
    let out = run_grid(&h, &ctl, point, f, un, &crate::NoProgress).unwrap();
    assert_eq!(out, Outcome::Stopped { done: 0, owned: 10 });
    ctl.deadline = None;
    let out = run_grid(&h, &ctl, point, f, un, &crate::NoProgress).unwrap();
    assert!(matches!(out, Outcome::Complete(ix) if ix.len() == 10 && all::<f64>(&ix).len() == 10));
}

/// Found by the `checkpoint_reader` fuzz target
/// (fuzz/corpus/checkpoint_reader/shard_of_zero.jsonl): a header with shard `1/0` made the
/// reader and `merge` divide by zero.
#[test]
fn a_header_with_an_invalid_shard_is_corrupt_not_a_panic() {
    for (k, n) in [(1, 0), (0, 0), (0, 3), (4, 3)] {
        let h = header(4, Shard { k, n });
        for text in [file_with(&h, &[]), file_with(&h, &[(0, 1.0)])] {
            assert!(
                matches!(
                    parse::<f64>("f", text.as_bytes()),
                    Err(CheckpointError::Corrupt { line: 1, .. })
                ),
                "{k}/{n}"
            );
            let p = tmp(&format!("shard-{k}-{n}"));
            std::fs::write(&p, &text).unwrap();
            assert!(matches!(
                merge::<f64>(std::slice::from_ref(&p)),
                Err(CheckpointError::Corrupt { line: 1, .. })
            ));
        }
        assert!(!Shard { k, n }.owns(0));
    }
}

#[test]
fn a_garbled_grid_size_is_refused_before_allocating() {
    let h = header(MAX_POINTS + 1, Shard::WHOLE);
    let text = file_with(&h, &[(0, 1.0)]);
    assert!(matches!(
        parse::<f64>("f", text.as_bytes()),
        Err(CheckpointError::Corrupt { line: 1, .. })
    ));
}

#[test]
fn shard_parser() {
    assert_eq!(Shard::parse("2/7").unwrap(), Shard { k: 2, n: 7 });
    for bad in ["0/3", "4/3", "1/0", "x/2", "3", "", "1/2/3"] {
        assert!(Shard::parse(bad).is_err(), "{bad}");
    }
}

#[test]
fn a_merge_with_points_missing_names_the_shards_and_the_points() {
    // 3 shards of 20 points: shard 2 stopped after 2 of its 7 points, shard 3 lacks point 8
    let n = 3;
    let owned = |k: usize| (k - 1..20).step_by(n).collect::<Vec<_>>();
    let mut paths = Vec::new();
    for k in 1..=n {
        let kept: Vec<(usize, f64)> = match k {
            2 => owned(2)[..2].iter().map(|&i| (i, 1.0)).collect(),
            3 => owned(3)
                .into_iter()
                .filter(|&i| i != 8)
                .map(|i| (i, 1.0))
                .collect(),
            _ => owned(k).into_iter().map(|i| (i, 1.0)).collect(),
        };
        let p = tmp(&format!("gap-{k}"));
        std::fs::write(&p, file_with(&header(20, Shard { k, n }), &kept)).unwrap();
        paths.push(p);
    }
    let paths: Vec<PathBuf> = paths.iter().map(|p| p.to_path_buf()).collect();
    let err = merge::<f64>(&paths).unwrap_err();
    let CheckpointError::MissingPoints {
        missing,
        points,
        shards,
        first,
    } = &err
    else {
        panic!("{err:?}")
    };
    assert_eq!((*missing, *points), (5 + 1, 20));
    assert_eq!(
        shards,
        &vec![
            ShardGap {
                k: 2,
                n: 3,
                missing: 5,
                owned: 7
            },
            ShardGap {
                k: 3,
                n: 3,
                missing: 1,
                owned: 6
            },
        ]
    );
    // shard 2 holds 1 and 4; it misses 7, 10, 13, 16, 19; shard 3 misses 8
    assert_eq!(first, &vec![7, 8, 10, 13, 16, 19]);
    let text = err.to_string();
    assert!(text.contains("shard 2/3: 5 of 7") && text.contains("7, 8, 10, 13, 16, 19"));
}

#[test]
fn records_read_back_in_index_order_whatever_the_order_in_the_files() {
    // records written in reverse and shuffled order: the reader seeks back and forth
    let h = header(9, Shard::WHOLE);
    let order = [8, 3, 5, 0, 7, 1, 6, 2, 4];
    let recs: Vec<(usize, f64)> = order.iter().map(|&i| (i, i as f64 * 0.5)).collect();
    let p = tmp("shuffled");
    std::fs::write(&p, file_with(&h, &recs)).unwrap();
    let ix = merge::<f64>(std::slice::from_ref(&p)).unwrap();
    let back = all::<f64>(&ix);
    assert_eq!(
        back.iter().map(|r| (r.index, r.result)).collect::<Vec<_>>(),
        (0..9).map(|i| (i, i as f64 * 0.5)).collect::<Vec<_>>()
    );
}

#[test]
fn chains_shard_in_blocks_and_a_split_chain_is_refused() {
    // 2 blocks of 4 points, one chain a block: shard 2/2 runs the second chain only, each
    // point the running sum of the indices of its chain so far
    let blocks_file = tmp("blocks");
    let run = |h: &Header, chains: &[Vec<usize>], file: &TmpFile| {
        let ctl = RunControl {
            path: file.to_path_buf(),
            resume: false,
            deadline: None,
        };
        let chains = Chains {
            chains,
            point: |i: usize| GridPoint {
                index: i,
                indices: vec![i],
                params: json!({"x": i}),
            },
            start: |_: usize| 0.0,
            compute: |p: &GridPoint, _: usize, s: &f64| s + p.index as f64,
            carry: |_: f64, r: &f64| *r,
            unrepresentable: |_: &GridPoint, _: String| -1.0,
        };
        run_chains(h, &ctl, chains, &crate::NoProgress)
    };
    let blocks = vec![(0..4).collect::<Vec<_>>(), (4..8).collect()];
    let h = header(8, Shard { k: 2, n: 2 }).in_blocks(4);
    let Ok(Outcome::Complete(ix)) = run(&h, &blocks, &blocks_file) else {
        panic!("shard 2/2 of the blocks")
    };
    let got: Vec<(usize, f64)> = all::<f64>(&ix)
        .iter()
        .map(|r| (r.index, r.result))
        .collect();
    assert_eq!(got, vec![(4, 4.0), (5, 9.0), (6, 15.0), (7, 22.0)]);
    assert!(!h.owns(3) && h.owns(4) && h.owns(7));
    // a chain across the blocks of two shards cannot run in either
    let split = vec![(0..6).collect::<Vec<_>>(), (6..8).collect()];
    assert!(matches!(
        run(&h, &split, &tmp("split")),
        Err(CheckpointError::InvalidShard { .. })
    ));
}
