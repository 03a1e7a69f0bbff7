# Images that must be refused (ImageError, exit 2) and the two that must pass.
# file: name in this folder; ok: true for a valid image; message: fragments of the error.
- {file: good.png, ok: true}
- {file: good.jpg, ok: true}
- {file: signature_only.png, message: ["is not an image"]}
- {file: truncated.png, message: ["damaged PNG", "Truncated"]}
- {file: truncated.jpg, message: ["damaged JPEG", "Truncated"]}
- {file: bad_checksum.png, message: ["damaged PNG", "checksum"]}
- {file: huge_20000x20000.png, message: ["decompression bomb"]}
- {file: claims_2e31x2e31.png, message: ["decompression bomb"]}
- {file: small.gif, message: ["is GIF", "expected PNG or JPEG"]}
- {file: not_an_image.png, message: ["is not an image"]}
