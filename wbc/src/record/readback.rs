//! Reading a recording back (for tests and scripts): rows logged per entity path, with the pinned
//! rerun crates' own decoder.

use super::{rerun_error, RecordError};
use rerun::external::re_log_encoding::{Decoder, DecoderIterator};
use rerun::external::re_log_types::LogMsg;
use rerun::log::Chunk;
use std::collections::BTreeMap;

fn open(
    path: &str,
) -> Result<DecoderIterator<LogMsg, std::io::BufReader<std::fs::File>>, RecordError> {
    let file = std::fs::File::open(path).map_err(|e| RecordError::Io {
        path: path.to_string(),
        reason: e.to_string(),
    })?;
    Decoder::<LogMsg>::decode_eager(std::io::BufReader::new(file)).map_err(|e| rerun_error(path, e))
}

/// Per entity path, the number of rows (log calls) that decode before the first error, and that
/// error if any: what a truncated recording (a full disk, a killed process) still holds.
pub fn entity_rows_prefix(
    path: &str,
) -> Result<(BTreeMap<String, usize>, Option<String>), RecordError> {
    let decoder = open(path)?;
    let mut rows = BTreeMap::new();
    for msg in decoder {
        let msg = match msg {
            Ok(m) => m,
            Err(e) => return Ok((rows, Some(e.to_string()))),
        };
        if let LogMsg::ArrowMsg(_, arrow) = msg {
            match Chunk::from_arrow_msg(&arrow) {
                Ok(chunk) => {
                    *rows.entry(chunk.entity_path().to_string()).or_insert(0) += chunk.num_rows()
                }
                Err(e) => return Ok((rows, Some(e.to_string()))),
            }
        }
    }
    Ok((rows, None))
}

/// Per entity path, the number of rows (log calls) in the file; fails on a file that does not
/// decode.
pub fn entity_rows(path: &str) -> Result<BTreeMap<String, usize>, RecordError> {
    let decoder = open(path)?;
    let mut rows = BTreeMap::new();
    for msg in decoder {
        let msg = msg.map_err(|e| rerun_error(path, e))?;
        if let LogMsg::ArrowMsg(_, arrow) = msg {
            let chunk = Chunk::from_arrow_msg(&arrow).map_err(|e| rerun_error(path, e))?;
            *rows.entry(chunk.entity_path().to_string()).or_insert(0) += chunk.num_rows();
        }
    }
    Ok(rows)
}
