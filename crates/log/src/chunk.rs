//! A chunk's content and the records in it, read without trusting any
//! length a record states: the content is uncompressed into exactly the size
//! the chunk's header states and checked against its CRC, and each record's
//! length must fit in what is left.

/// A little-endian u64 from the first 8 bytes of `b`.
pub(super) fn le_u64(b: &[u8]) -> u64 {
    let mut a = [0u8; 8];
    a.copy_from_slice(&b[..8]);
    u64::from_le_bytes(a)
}

/// A chunk's records, uncompressed into exactly the size its header states
/// (at most [`MAX_CHUNK_BYTES`](super::MAX_CHUNK_BYTES), checked before) and checked against its CRC.
/// Done here rather than by `mcap`'s chunk reader, which reserves whatever
/// length a corrupted record inside claims before reading it.
pub(super) fn chunk_content(
    header: &mcap::records::ChunkHeader,
    data: &[u8],
) -> Result<Vec<u8>, String> {
    let size = usize::try_from(header.uncompressed_size)
        .map_err(|_| format!("{} bytes uncompressed", header.uncompressed_size))?;
    let content = match header.compression.as_str() {
        "" => data.to_vec(),
        "zstd" => zstd::bulk::decompress(data, size).map_err(|e| format!("zstd: {e}"))?,
        other => {
            return Err(format!(
                "compression {other:?} is not read (\"zstd\" or none)"
            ))
        }
    };
    if content.len() != size {
        return Err(format!(
            "{} bytes uncompressed, the header states {size} (corrupted)",
            content.len()
        ));
    }
    if header.uncompressed_crc != 0 {
        let crc = crc32fast::hash(&content);
        if crc != header.uncompressed_crc {
            return Err(format!(
                "the content's CRC is {crc:08x}, the header records {:08x} (corrupted)",
                header.uncompressed_crc
            ));
        }
    }
    Ok(content)
}

/// Each record of a chunk's `content` in turn, to `each`: a record's stated
/// length must fit in what is left of the chunk.
pub(super) fn chunk_records(
    content: &[u8],
    mut each: impl FnMut(mcap::records::Record<'_>) -> Result<(), String>,
) -> Result<(), String> {
    let mut pos = 0;
    while pos < content.len() {
        let left = content.len() - pos;
        if left < 9 {
            return Err(format!(
                "a record's opcode and length cut short at {pos}: {left} of 9 bytes"
            ));
        }
        let op = content[pos];
        let len = le_u64(&content[pos + 1..pos + 9]);
        if len > (left - 9) as u64 {
            return Err(format!(
                "record 0x{op:02x} at {pos} claims {len} bytes, {} remain (corrupted)",
                left - 9
            ));
        }
        let body = &content[pos + 9..pos + 9 + len as usize];
        let rec =
            mcap::parse_record(op, body).map_err(|e| format!("record 0x{op:02x} at {pos}: {e}"))?;
        each(rec)?;
        pos += 9 + len as usize;
    }
    Ok(())
}
