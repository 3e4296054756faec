from sketch2scene.errors import codes_csharp, codes_document
from sketch2scene.jsonio import schemas_dir


def test_error_codes_json_is_generated_from_errors_py():
    # Regenerate with `make codes` after adding a code.
    assert (schemas_dir() / "error-codes.json").read_text("utf-8") == codes_document()


def test_csharp_error_codes_are_generated_from_errors_py():
    cs = schemas_dir().parent / "unity_package" / "Runtime" / "Core" / "ErrorCodes.cs"
    assert cs.read_text("utf-8") == codes_csharp()
