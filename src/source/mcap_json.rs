//! Raw messages of one topic of an MCAP file, for the JSON side channels (the simulator's and
//! an operator's `/vib/<site>/trains` log): (log time ns, payload bytes) in log-time order. The
//! payload is returned undecoded; the caller parses its JSON. A damaged tail ends the scan and
//! what was read is returned with the error.

use super::error::SourceError;
use std::path::Path;

/// Messages of the topics `wanted` selects in `path`: (topic, log time ns, payload).
#[allow(clippy::type_complexity)]
pub fn read_topics(
    path: &Path,
    wanted: &dyn Fn(&str) -> bool,
) -> (Vec<(String, u64, Vec<u8>)>, Option<SourceError>) {
    let map = match super::mcap_read::map_file(path) {
        Ok(m) => m,
        Err(e) => return (Vec::new(), Some(e)),
    };
    let mut out = Vec::new();
    let mut err = None;
    match mcap::MessageStream::new(&map) {
        Ok(stream) => {
            for m in stream {
                match m {
                    Ok(m) if wanted(&m.channel.topic) => {
                        out.push((m.channel.topic.clone(), m.log_time, m.data.into_owned()))
                    }
                    Ok(_) => {}
                    Err(e) => {
                        err = Some(SourceError::InvalidField {
                            context: path.display().to_string(),
                            field: "message",
                            reason: format!("reading messages: {e}"),
                        });
                        break;
                    }
                }
            }
        }
        Err(e) => {
            err = Some(SourceError::InvalidField {
                context: path.display().to_string(),
                field: "file",
                reason: format!("{e}"),
            })
        }
    }
    out.sort_by_key(|(_, t, _)| *t);
    (out, err)
}
