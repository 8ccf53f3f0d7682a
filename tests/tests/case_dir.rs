// SPDX-License-Identifier: GPL-3.0-or-later
//! `tandem run DIR` where DIR holds a case.toml runs it (issue 8, item 9), on the real codes; a
//! directory that is neither that nor a CFDEM case says what was expected.

use tandem_tests::*;

#[test]
fn a_directory_holding_case_toml_is_run() {
    let case = settling("case-dir", &[("end_time = 0.15", "end_time = 0.01")], &[]);
    let dir = case.parent().unwrap();
    let out = root_of(&case).join("run");
    let (o, t) = run(&["run", dir.to_str().unwrap(), "--out", out.to_str().unwrap(), "--plain"]);
    assert!(o.status.success(), "{t}");
    assert!(t.contains("settling completed: 10 coupling steps"), "{t}");
    assert_eq!(report(&out)["case_file"], case.to_str().unwrap());

    let empty = root_of(&case).join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let (o, t) = run(&["run", empty.to_str().unwrap()]);
    assert!(!o.status.success());
    assert!(t.contains("neither a CFDEM case") && t.contains("case.toml"), "{t}");
}
