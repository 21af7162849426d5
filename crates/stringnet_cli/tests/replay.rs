//! `replay.html` end to end: every run writes it, `stringnet replay` rebuilds it, a hostile
//! scenario name neither breaks nor runs, and headless Chromium loads the page with no script
//! error, advances the timeline and shows the nets (checked on a screenshot).
//!
//! Chromium is `$CHROMIUM` or `/usr/bin/chromium` (`.ci/run` installs Debian's). Without it the
//! browser tests fail when `CI` is set and say so; elsewhere they print that they did not run.

#![allow(clippy::unwrap_used)]

mod common;

use common::{stringnet, temp_dir};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// The closed net's edge colour on the page (`page.js`, `COLOR.closed`).
const CLOSED_NET_RGB: [u8; 3] = [0x40, 0xe0, 0x80];
/// The page background (`page.js`, `COLOR.bg`).
const BACKGROUND_RGB: [u8; 3] = [0x0f, 0x13, 0x18];
const WINDOW: (u32, u32) = (1000, 700);

/// Runs `twelve-vs-four` (the shortest bundled run) into a fresh folder.
fn short_run(name: &str) -> PathBuf {
    let dir = temp_dir(name);
    let out = stringnet(&["run", "twelve-vs-four", "--out", dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    dir
}

/// The headless Chromium to use, or `None` (after saying why) when the test cannot run here.
fn chromium() -> Option<PathBuf> {
    let candidates = std::env::var_os("CHROMIUM")
        .map(PathBuf::from)
        .into_iter()
        .chain(["/usr/bin/chromium", "/usr/bin/chromium-browser"].map(PathBuf::from));
    for c in candidates {
        if c.is_file() {
            return Some(c);
        }
    }
    let why = "headless Chromium not found (install Debian's `chromium` or set CHROMIUM)";
    assert!(std::env::var_os("CI").is_none(), "CI is set but the browser test cannot run: {why}");
    eprintln!("NOT RUN: {why}");
    None
}

/// Runs Chromium headless on `page#hash` with `mode` (`--dump-dom` or `--screenshot=…`) and
/// returns its stdout; fails after two minutes.
fn headless(browser: &Path, page: &Path, hash: &str, mode: &str) -> String {
    // One browser at a time (the tests run in parallel; Chromium is heavy), each with its own
    // profile (a shared one makes the second instance hand its URL to the first and wait).
    static ONE_AT_A_TIME: Mutex<u32> = Mutex::new(0);
    let mut calls = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    *calls += 1;
    let profile = temp_dir(&format!("chromium-profile-{}", *calls));
    let url = format!("file://{}#{hash}", page.display());
    let mut child = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--use-angle=swiftshader",
            "--enable-unsafe-swiftshader",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--no-first-run",
            "--hide-scrollbars",
            &format!("--window-size={},{}", WINDOW.0, WINDOW.1),
            &format!("--user-data-dir={}", profile.display()),
            "--virtual-time-budget=3000",
            mode,
            &url,
        ])
        // To a file: a dumped DOM (over a megabyte) would fill a pipe that nobody reads yet.
        .stdout(std::fs::File::create(profile.join("stdout.html")).expect("chromium's stdout file"))
        .stderr(Stdio::null())
        .spawn()
        .expect("chromium starts");
    let deadline = Instant::now() + Duration::from_secs(120);
    loop {
        match child.try_wait().expect("waiting for chromium") {
            Some(_) => break,
            None if Instant::now() > deadline => {
                let _ = child.kill();
                panic!("chromium did not finish in 120 s on {url}");
            }
            None => std::thread::sleep(Duration::from_millis(100)),
        }
    }
    let out = std::fs::read(profile.join("stdout.html")).expect("chromium's stdout");
    let _ = std::fs::remove_dir_all(&profile);
    String::from_utf8_lossy(&out).into_owned()
}

/// The value of `attr` on the dumped DOM's `<body>`.
fn body_attr(dom: &str, attr: &str) -> Option<String> {
    let body = &dom[dom.find("<body")?..];
    let body = &body[..body.find('>')?];
    let at = body.find(&format!("{attr}=\""))? + attr.len() + 2;
    Some(body[at..].split('"').next()?.to_owned())
}

/// The time of the middle of the run's closed net, from its `net.json`.
fn closed_net_midpoint_s(dir: &Path) -> f64 {
    let nets: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("net.json")).unwrap()).unwrap();
    let closed = nets.as_array().unwrap().iter().find(|n| n["state"] == "closed").expect("a closed net");
    0.5 * (closed["t_from"].as_f64().unwrap() + closed["t_to"].as_f64().unwrap())
}

/// Pixels of the screenshot within 40 (per channel) of `rgb`, outside the HUD (legend, top
/// left) and the controls (bottom), and the number of pixels unlike the background there.
fn count_pixels(png_path: &Path, rgb: [u8; 3]) -> (usize, usize) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(png_path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = info.color_type.samples();
    assert!(channels >= 3, "unexpected PNG colour type {:?}", info.color_type);
    let (mut matching, mut drawn) = (0, 0);
    for y in 0..info.height as usize {
        for x in 0..info.width as usize {
            let hud = (x < 280 && y < 240) || y + 70 > info.height as usize;
            if hud {
                continue;
            }
            let p = &buf[(y * info.width as usize + x) * channels..][..3];
            let near =
                |c: [u8; 3], tol: i32| (0..3).all(|k| (i32::from(p[k]) - i32::from(c[k])).abs() <= tol);
            matching += usize::from(near(rgb, 40));
            drawn += usize::from(!near(BACKGROUND_RGB, 6));
        }
    }
    (matching, drawn)
}

#[test]
fn every_run_writes_a_self_contained_replay_page_and_replay_rebuilds_it() {
    let dir = short_run("replay-page");
    let page = std::fs::read_to_string(dir.join("replay.html")).expect("run wrote replay.html");
    assert!(page.len() < 5_000_000, "page is {} bytes", page.len());
    for (at, _) in page.match_indices("<script") {
        let tag = &page[at..at + page[at..].find('>').unwrap() + 1];
        assert!(tag == "<script>" || tag == "<script type=\"application/json\" id=\"run-data\">", "{tag}");
    }
    assert!(!page.contains("<link") && !page.contains("<img") && !page.contains("import("));
    assert!(page.contains("OrbitControls"), "the three.js bundle is embedded");
    let out = dir.join("again.html");
    let res = stringnet(&["replay", dir.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(res.status.success(), "{}", String::from_utf8_lossy(&res.stderr));
    assert_eq!(std::fs::read_to_string(&out).unwrap(), page, "replay rebuilds the run's page byte for byte");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn replay_of_a_broken_folder_names_the_file_and_field() {
    let dir = short_run("replay-broken");
    let net = std::fs::read_to_string(dir.join("net.json")).unwrap();
    std::fs::write(dir.join("net.json"), net.replacen("\"t_from\"", "\"t_start\"", 1)).unwrap();
    common::assert_input_error(&["replay", dir.to_str().unwrap()], "net.json: [0].t_from: missing");
    std::fs::remove_file(dir.join("events.json")).unwrap();
    common::assert_input_error(&["replay", dir.to_str().unwrap()], "events.json");
    assert!(!dir.join(".replay.html.tmp").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn chromium_loads_the_page_advances_the_timeline_and_shows_the_closed_net() {
    let Some(browser) = chromium() else { return };
    let dir = short_run("replay-browser");
    let page = dir.join("replay.html");
    let t_closed = closed_net_midpoint_s(&dir);

    let dom = headless(&browser, &page, &format!("t={t_closed:.2}"), "--dump-dom");
    assert_eq!(body_attr(&dom, "data-errors").as_deref(), Some("0"), "script errors: {dom:.2000}");
    assert_eq!(body_attr(&dom, "data-ready"), Some(format!("{t_closed:.2}")), "the timeline did not advance");
    assert!(dom.contains("phase: herding"), "the HUD shows the phase");

    // Without a time in the URL the run plays: the drawn time moves on by itself.
    let playing = headless(&browser, &page, "", "--dump-dom");
    assert_eq!(body_attr(&playing, "data-errors").as_deref(), Some("0"), "script errors while playing");
    let t_played: f64 = body_attr(&playing, "data-ready").unwrap().parse().unwrap();
    assert!(t_played > 0.5, "playback did not advance (t = {t_played} s)");

    let shot = dir.join("closed.png");
    headless(&browser, &page, &format!("t={t_closed:.2}"), &format!("--screenshot={}", shot.display()));
    let (net_pixels, drawn) = count_pixels(&shot, CLOSED_NET_RGB);
    assert!(drawn > 2000, "the screenshot is blank ({drawn} drawn pixels)");
    assert!(net_pixels > 300, "the closed net's colour is missing ({net_pixels} pixels)");

    // Before any net attaches the net's colour is absent: the colour check can fail.
    let early = dir.join("early.png");
    headless(&browser, &page, "t=1", &format!("--screenshot={}", early.display()));
    let (early_net_pixels, early_drawn) = count_pixels(&early, CLOSED_NET_RGB);
    assert!(early_drawn > 500, "the early screenshot is blank");
    assert!(early_net_pixels < 20, "net colour before any net: {early_net_pixels} pixels");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_hostile_scenario_name_neither_breaks_nor_runs_in_the_page() {
    let dir = temp_dir("replay-hostile");
    let name = "</script><script>alert(1)</script>";
    let default =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/default.toml"))
            .unwrap();
    let toml = default.replacen("name = \"default\"", &format!("name = {name:?}"), 1).replacen(
        "t_max_s = 600.0",
        "t_max_s = 3.0",
        1,
    );
    assert!(toml.contains(name) && toml.contains("t_max_s = 3.0"), "default.toml changed shape");
    let file = dir.join("hostile.toml");
    std::fs::write(&file, toml).unwrap();
    let out = dir.join("run");
    let res = stringnet(&["run", file.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(res.status.success(), "{}", String::from_utf8_lossy(&res.stderr));
    let page = std::fs::read_to_string(out.join("replay.html")).unwrap();
    assert!(!page.contains(name), "the name is embedded unescaped");
    assert_eq!(page.matches("<script").count(), 4, "the page has exactly its own four scripts");
    assert!(page.contains("&lt;/script&gt;&lt;script&gt;alert(1)&lt;/script&gt;"), "the title is escaped");

    let Some(browser) = chromium() else { return };
    let dom = headless(&browser, &out.join("replay.html"), "t=end", "--dump-dom");
    assert_eq!(body_attr(&dom, "data-errors").as_deref(), Some("0"), "script errors: {dom:.2000}");
    assert!(body_attr(&dom, "data-ready").is_some(), "the page did not draw");
    let title = "<div id=\"title\">&lt;/script&gt;&lt;script&gt;alert(1)&lt;/script&gt; · timeout";
    assert!(dom.contains(title), "the name is not shown as text");
    let _ = std::fs::remove_dir_all(&dir);
}
