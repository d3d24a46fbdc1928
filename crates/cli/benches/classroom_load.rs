//! The classroom server under a class's load: 30 phones upload a 4032×3024 photo at the same
//! moment over the loopback to `hpl serve --demo 30`. Every request must be answered with the
//! reading (a 503 is retried after its `Retry-After`, as the page does); the benchmark prints
//! the latency from the first send to the answer (p50, p95, max), the retries, and the
//! server's peak memory (VmHWM).
//!
//! `cargo bench -p hpl-cli --bench classroom_load` (`HPL_LOAD_PHONES=N` for another count).

use std::io::{Read, Write};
use std::net::TcpStream;
use std::process::{Command, Stdio};
use std::sync::{Arc, Barrier};
use std::time::{Duration, Instant};

const BOUNDARY: &str = "hplloadboundary";

/// A phone-size photo: the example sheet at 4032×3024 with a phone sensor's grain (±6 levels,
/// a fixed pseudo-random sequence), JPEG quality 90, which makes it about as large as a phone's
/// photo of a sheet.
fn phone_photo() -> Vec<u8> {
    let sheet = image::open(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/sheet.jpg"
    ))
    .expect("examples/sheet.jpg")
    .to_rgb8();
    let mut big =
        image::imageops::resize(&sheet, 4032, 3024, image::imageops::FilterType::Triangle);
    let mut state: u32 = 0x9e37_79b9;
    for p in big.pixels_mut() {
        for c in p.0.iter_mut() {
            state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            let grain = (state >> 24) as i32 % 13 - 6;
            *c = (i32::from(*c) + grain).clamp(0, 255) as u8;
        }
    }
    let mut out = std::io::Cursor::new(Vec::new());
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut out, 90)
        .encode_image(&big)
        .expect("encode");
    out.into_inner()
}

/// POSTs the photo; the status, the `Retry-After` seconds and the body.
fn upload(host: &str, code: &str, body: &[u8]) -> (u16, Option<u64>, String) {
    let mut stream = TcpStream::connect(host).expect("connect");
    stream
        .set_read_timeout(Some(Duration::from_secs(120)))
        .unwrap();
    let head = format!(
        "POST /api/groups/{code}/photos HTTP/1.1\r\nHost: {host}\r\nConnection: close\r\n\
         Content-Type: multipart/form-data; boundary={BOUNDARY}\r\nContent-Length: {}\r\n\r\n",
        body.len()
    );
    stream.write_all(head.as_bytes()).unwrap();
    stream.write_all(body).unwrap();
    let mut response = Vec::new();
    stream.read_to_end(&mut response).unwrap();
    let text = String::from_utf8_lossy(&response).into_owned();
    let status = text
        .split_whitespace()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(0);
    let retry = text
        .lines()
        .find(|l| l.to_ascii_lowercase().starts_with("retry-after:"))
        .and_then(|l| l.split(':').nth(1))
        .and_then(|v| v.trim().parse().ok());
    let body = text
        .split_once("\r\n\r\n")
        .map(|(_, b)| b.to_owned())
        .unwrap_or_default();
    (status, retry, body)
}

fn peak_kib(pid: u32) -> Option<u64> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    status
        .lines()
        .find(|l| l.starts_with("VmHWM:"))?
        .split_whitespace()
        .nth(1)?
        .parse()
        .ok()
}

fn percentile(sorted: &[Duration], p: f64) -> Duration {
    let i = ((sorted.len() as f64 * p).ceil() as usize).clamp(1, sorted.len()) - 1;
    sorted[i]
}

fn main() {
    let phones: usize = std::env::var("HPL_LOAD_PHONES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(30);
    let photo = phone_photo();
    let mut body = format!(
        "--{BOUNDARY}\r\nContent-Disposition: form-data; name=\"photo\"; filename=\"IMG.jpg\"\r\n\
         Content-Type: image/jpeg\r\n\r\n"
    )
    .into_bytes();
    body.extend_from_slice(&photo);
    body.extend_from_slice(format!("\r\n--{BOUNDARY}--\r\n").as_bytes());
    let body = Arc::new(body);

    let data = tempfile::tempdir().unwrap();
    let mut server = Command::new(env!("CARGO_BIN_EXE_hpl"))
        .args([
            "serve",
            "--addr",
            "127.0.0.1:0",
            "--demo",
            &phones.to_string(),
            "--data",
        ])
        .arg(data.path())
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("hpl serve");
    let mut out = server.stdout.take().unwrap();
    let mut printed = String::new();
    let mut buf = [0u8; 4096];
    while printed.lines().filter(|l| l.starts_with("group ")).count() < phones {
        let n = out.read(&mut buf).expect("the server's output");
        assert!(n > 0, "the server ended: {printed}");
        printed.push_str(&String::from_utf8_lossy(&buf[..n]));
    }
    let host = printed
        .lines()
        .find_map(|l| l.strip_prefix("teacher: http://"))
        .and_then(|rest| rest.split('/').next())
        .expect("the teacher line")
        .to_owned();
    let codes: Vec<String> = printed
        .lines()
        .filter_map(|l| l.strip_prefix("group "))
        // NAME CODE URL: the code is the second field from the end.
        .map(|l| l.split_whitespace().rev().nth(1).unwrap().to_owned())
        .collect();

    // One photo alone first, for comparison.
    let alone = Instant::now();
    let (status, _, _) = upload(&host, &codes[0], &body);
    assert_eq!(status, 200);
    let alone = alone.elapsed();

    let barrier = Arc::new(Barrier::new(phones));
    let threads: Vec<_> = codes
        .iter()
        .map(|code| {
            let (host, code, body, barrier) = (
                host.clone(),
                code.clone(),
                Arc::clone(&body),
                Arc::clone(&barrier),
            );
            std::thread::spawn(move || {
                barrier.wait();
                let start = Instant::now();
                let mut retries = 0;
                loop {
                    let (status, retry, answer) = upload(&host, &code, &body);
                    match status {
                        200 => {
                            let value: serde_json::Value = serde_json::from_str(&answer).unwrap();
                            assert_eq!(value["program"].as_array().map(Vec::len), Some(8));
                            return (start.elapsed(), retries);
                        }
                        503 => {
                            retries += 1;
                            std::thread::sleep(Duration::from_secs(retry.unwrap_or(2)));
                        }
                        other => panic!("answer {other}: {answer}"),
                    }
                }
            })
        })
        .collect();
    let mut latencies = Vec::new();
    let mut retries = 0;
    for t in threads {
        let (latency, r) = t.join().expect("a phone");
        latencies.push(latency);
        retries += r;
    }
    latencies.sort();
    let peak = peak_kib(server.id());
    let _ = Command::new("kill").arg(server.id().to_string()).status();
    let _ = server.wait();
    println!(
        "classroom load: {phones} phones, photo {:.1} MB (4032×3024): all {phones} answered with the reading; \
         p50 {:.2} s, p95 {:.2} s, max {:.2} s; {retries} retries after 503; one photo alone {:.2} s; \
         server peak memory {} MiB",
        photo.len() as f64 / 1e6,
        percentile(&latencies, 0.50).as_secs_f64(),
        percentile(&latencies, 0.95).as_secs_f64(),
        latencies.last().unwrap().as_secs_f64(),
        alone.as_secs_f64(),
        peak.map_or_else(|| "?".to_owned(), |k| (k / 1024).to_string())
    );
}
