#![no_main]
//! Any request to `retroanim view`, through the same checks and handlers as a connection's,
//! with both games' character archives loaded. The input picks the method, the `Host` headers
//! and how the token is given (right, wrong or missing), then holds the rest of the target and
//! the body. Nothing may panic or answer 500; a request without the right `Host` or token is
//! refused (403) before anything else; every answer has a content type and no CORS header.
use libfuzzer_sys::fuzz_target;
use retroanim_view::fuzzing::Handler;
use retroanim_view::{Inputs, NamedFile};

const TOKEN: &str = "00112233445566778899aabbccddeeff";
const PORT: u16 = 8123;

fn handler() -> Handler {
    let file = |name: &str, bytes: &[u8]| NamedFile {
        name: name.into(),
        bytes: bytes.to_vec(),
    };
    let inputs = Inputs {
        paks: vec![
            file(
                "mp1.pak",
                include_bytes!("../../tests-data/vectors-character/characters.pak"),
            ),
            file(
                "mp2.pak",
                include_bytes!("../../tests-data/vectors-echoes-character/characters.pak"),
            ),
        ],
        ..Inputs::default()
    };
    Handler::new(inputs, TOKEN, PORT, 1 << 16).expect("the vector archives load")
}

fuzz_target!(|data: &[u8]| {
    let Some((&[how, host], rest)) = data.split_first_chunk::<2>() else {
        return;
    };
    // The target's tail and the body, split at the first NUL.
    let (tail, body) = match rest.iter().position(|&b| b == 0) {
        Some(i) => (&rest[..i], rest[i + 1..].to_vec()),
        None => (rest, Vec::new()),
    };
    let method: &[u8] = match how & 3 {
        0 => b"GET",
        1 => b"POST",
        2 => b"PUT",
        _ => b"OPTIONS",
    };
    let token_ok = how & 0x0C == 0x04 || how & 0x0C == 0x08;
    let mut target = match how & 0x0C {
        0x04 => format!("/t/{TOKEN}/").into_bytes(),
        0x08 => b"/".to_vec(),
        0x0C => b"/t/0123456789abcdef0123456789abcdef/".to_vec(),
        _ => b"/".to_vec(),
    };
    target.extend_from_slice(tail);
    if how & 0x0C == 0x08 {
        let sep = if tail.contains(&b'?') { "&" } else { "?" };
        target.extend_from_slice(format!("{sep}token={TOKEN}").as_bytes());
    }
    let good_host = format!("127.0.0.1:{PORT}");
    let hosts: Vec<&[u8]> = match host & 3 {
        0 => vec![good_host.as_bytes()],
        1 => vec![b"evil.example:8123"],
        2 => vec![],
        _ => vec![good_host.as_bytes(), b"localhost:8123"],
    };
    let host_ok = host & 3 == 0;
    let mut headers: Vec<(&str, &[u8])> = hosts.into_iter().map(|h| ("host", h)).collect();
    let length = body.len().to_string();
    if host & 4 != 0 {
        headers.push(("content-length", length.as_bytes()));
    }
    let handler = handler();
    let Some(answer) = handler.answer(method, &target, &headers, body) else {
        return;
    };
    assert_ne!(
        answer.status,
        500,
        "{}",
        String::from_utf8_lossy(&answer.body)
    );
    if !host_ok {
        assert_eq!(answer.status, 403);
    }
    if !token_ok && answer.status != 403 {
        // Only a tail that happens to carry the token itself may pass.
        let t = String::from_utf8_lossy(&target);
        assert!(t.contains(TOKEN), "{t}: {}", answer.status);
    }
    assert!(answer.headers.iter().any(|(k, _)| k == "content-type"));
    assert!(answer
        .headers
        .iter()
        .all(|(k, _)| !k.starts_with("access-control-")));
});
