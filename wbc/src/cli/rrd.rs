//! Reading a recording back (for tests and `wbc rrd-stats`): rows logged per entity path, with the
//! pinned rerun crates' own decoder.

use rerun::external::re_log_encoding::Decoder;
use rerun::external::re_log_types::LogMsg;
use rerun::log::Chunk;
use std::collections::BTreeMap;

/// Per entity path, the number of rows (log calls) that decode before the first error, and that
/// error if any: what a truncated recording (a full disk, a killed process) still holds.
pub fn entity_rows_prefix(path: &str) -> Result<(BTreeMap<String, usize>, Option<String>), String> {
    let file = std::fs::File::open(path).map_err(|e| format!("{path}: {e}"))?;
    let reader = std::io::BufReader::new(file);
    let decoder = Decoder::<LogMsg>::decode_eager(reader).map_err(|e| format!("{path}: {e}"))?;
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
pub fn entity_rows(path: &str) -> Result<BTreeMap<String, usize>, String> {
    let file = std::fs::File::open(path).map_err(|e| format!("{path}: {e}"))?;
    let reader = std::io::BufReader::new(file);
    let decoder = Decoder::<LogMsg>::decode_eager(reader).map_err(|e| format!("{path}: {e}"))?;
    let mut rows = BTreeMap::new();
    for msg in decoder {
        let msg = msg.map_err(|e| format!("{path}: {e}"))?;
        if let LogMsg::ArrowMsg(_, arrow) = msg {
            let chunk = Chunk::from_arrow_msg(&arrow).map_err(|e| format!("{path}: {e}"))?;
            *rows.entry(chunk.entity_path().to_string()).or_insert(0) += chunk.num_rows();
        }
    }
    Ok(rows)
}
