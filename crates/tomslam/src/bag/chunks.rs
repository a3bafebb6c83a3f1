//! The layout of an MCAP file's uncompressed chunks, checked before the file is read: every
//! record inside a chunk lies inside the chunk.
//!
//! The `mcap` crate's reader takes the lengths of the records inside a chunk on trust. One
//! that runs past its chunk's end makes the reader read on into the next records and then
//! overflow its count of the chunk's remaining bytes (a panic where overflow is checked, a
//! garbled read where it is not). A damaged byte in a length field is enough.
//!
//! Layout (MCAP specification, "Records"): after the 8 magic bytes, records of an opcode
//! (`u8`), a length (`u64`, little-endian) and that many bytes. A chunk (opcode `0x06`) holds
//! `message_start_time`, `message_end_time`, `uncompressed_size` (`u64` each),
//! `uncompressed_crc` (`u32`), `compression` (a `u32`-prefixed string) and `records` (a
//! `u64`-prefixed byte array of records in the same layout). Those fields are read with the
//! reader's own parser ([`mcap::parse_record`]); the records inside are walked here.

/// Opcode of a chunk record.
const CHUNK: u8 = 0x06;
/// Opcode of the footer: no chunk follows it.
const FOOTER: u8 = 0x02;
/// Opcode and length of a record.
const HEAD: usize = 9;

/// A broken chunk: where it starts in the file and what is wrong.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BadChunk {
    /// Byte offset of the chunk record in the file.
    pub at: usize,
    /// What is wrong.
    pub what: String,
}

/// Checks every chunk of an MCAP file up to its footer. A file that does not start with the
/// magic bytes, or whose top-level records run past its end, passes: the reader reports
/// those itself, as a truncated file.
///
/// # Errors
/// The first chunk whose fields or inner records do not fit in it.
pub fn check_chunks(bytes: &[u8]) -> Result<(), BadChunk> {
    if !bytes.starts_with(mcap::MAGIC) {
        return Ok(());
    }
    let mut at = mcap::MAGIC.len();
    while let Some((opcode, body, next)) = record(bytes, at) {
        match opcode {
            CHUNK => check_chunk(body).map_err(|what| BadChunk { at, what })?,
            FOOTER => break,
            _ => {}
        }
        at = next;
    }
    Ok(())
}

/// The record at `at` of `bytes`: opcode, body and the offset after it; `None` where its head
/// or body does not fit.
fn record(bytes: &[u8], at: usize) -> Option<(u8, &[u8], usize)> {
    let head = bytes.get(at..at.checked_add(HEAD)?)?;
    let len = u64::from_le_bytes(head[1..].try_into().ok()?);
    let start = at + HEAD;
    let end = start.checked_add(usize::try_from(len).ok()?)?;
    Some((head[0], bytes.get(start..end)?, end))
}

fn check_chunk(body: &[u8]) -> Result<(), String> {
    // The chunk's own fields are parsed by the reader's parser, which checks that the records
    // field fits in the chunk; what it does not check is the records inside it.
    let (compression, records) = match mcap::parse_record(CHUNK, body) {
        Ok(mcap::records::Record::Chunk { header, data }) => (header.compression, data),
        Ok(_) => return Ok(()),
        Err(mcap::McapError::BadChunkLength { header, available }) => {
            return Err(format!(
                "its records field ({header} bytes) runs past its end ({available} bytes left)"
            ));
        }
        Err(e) => return Err(format!("its header: {e}")),
    };
    if !compression.is_empty() {
        // The reader refuses compressed chunks with its own error.
        return Ok(());
    }
    let mut k = 0;
    while k < records.len() {
        k = record(&records, k)
            .map(|(_, _, next)| next)
            .ok_or_else(|| {
                format!(
                    "the record at byte {k} of its records runs past their end ({} bytes)",
                    records.len()
                )
            })?;
    }
    Ok(())
}
