//! The request handler without a socket (feature `fuzzing`), so that the fuzz target
//! `view_request` can send any request through the same checks and handlers as a connection.

use crate::http::{handle, Shared};
use crate::{library::Library, Inputs, ViewError};
use bytes::Bytes;
use http_body_util::{BodyExt, Full};
use hyper::Request;
use std::sync::Arc;

/// One answer: status, headers (name, value) and body.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Answer {
    /// The HTTP status.
    pub status: u16,
    /// Every header, names in lower case.
    pub headers: Vec<(String, Vec<u8>)>,
    /// The body.
    pub body: Vec<u8>,
}

/// A viewer's state and handler, answering requests handed to it.
pub struct Handler {
    shared: Arc<Shared>,
    runtime: tokio::runtime::Runtime,
}

impl Handler {
    /// Loads `inputs` as [`crate::Viewer::start`] does, for a server that would listen on
    /// `port` with session token `token`.
    pub fn new(inputs: Inputs, token: &str, port: u16, max_upload: u64) -> Result<Self, ViewError> {
        let library = Library::load(inputs)?;
        let runtime = tokio::runtime::Builder::new_current_thread()
            .build()
            .map_err(ViewError::Runtime)?;
        Ok(Handler {
            shared: Arc::new(Shared::new(library, token.into(), port, max_upload)),
            runtime,
        })
    }

    /// Answers one request. `None` when the parts do not make a request (a method, target or
    /// header that HTTP's grammar rejects, which the connection would refuse before this).
    pub fn answer(
        &self,
        method: &[u8],
        target: &[u8],
        headers: &[(&str, &[u8])],
        body: Vec<u8>,
    ) -> Option<Answer> {
        let mut b = Request::builder()
            .method(hyper::Method::from_bytes(method).ok()?)
            .uri(hyper::Uri::try_from(target).ok()?);
        for (k, v) in headers {
            b = b.header(*k, hyper::header::HeaderValue::from_bytes(v).ok()?);
        }
        let req = b.body(Full::new(Bytes::from(body))).ok()?;
        let shared = self.shared.clone();
        let reply = self.runtime.block_on(handle(shared, req));
        let (parts, body) = reply.into_parts();
        let body = self
            .runtime
            .block_on(body.collect())
            .map(|c| c.to_bytes().to_vec())
            .unwrap_or_default();
        Some(Answer {
            status: parts.status.as_u16(),
            headers: parts
                .headers
                .iter()
                .map(|(k, v)| (k.as_str().to_string(), v.as_bytes().to_vec()))
                .collect(),
            body,
        })
    }
}
