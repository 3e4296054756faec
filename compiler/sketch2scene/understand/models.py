"""Local models through Hugging Face transformers, loaded from folders only (never
the hub): a monocular depth model (Depth-Anything V2 Small, Apache-2.0, through
AutoModelForDepthEstimation), an open-vocabulary detector (OWLv2) for the category
names, and SAM prompted with the detector's boxes for the masks (Grounded-SAM).

torch and transformers are optional (`pip install .[understand]`) and imported
here, lazily; nothing else in the package imports them.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..defaults import DETECTION_MIN_BOX_PX, INPAINT_MAX_PX
from ..errors import Problem, S2SError, fail

CONFIG_FILES = ("config.json",)
WEIGHT_FILES = ("model.safetensors", "pytorch_model.bin")
PROCESSOR_FILES = ("preprocessor_config.json", "processor_config.json")
EXTRA = "pip install '.[understand]'  (torch==2.13.0 CPU, transformers, diffusers, opencv-contrib-python-headless)"


def _torch():
    try:
        import torch
        import transformers
    except ImportError as exc:
        raise fail("S2S-E130", f"`understand` needs the optional models extra: {EXTRA}", actual=str(exc)) from None
    transformers.logging.set_verbosity_error()  # our own progress lines say what runs
    transformers.utils.logging.disable_progress_bar()
    return torch


def check_model_folder(path: Path, what: str, option: str) -> Path:
    """The folder of a model saved with save_pretrained: config, weights, processor."""
    path = Path(path)
    if not path.is_dir():
        raise S2SError(Problem("S2S-E131", f"{option}: no {what} folder here (give a local folder written by "
                               f"save_pretrained, e.g. a copy of the model from the Hugging Face hub; nothing is "
                               f"downloaded)", file=str(path), expected="a folder"))
    missing = []
    for group in (CONFIG_FILES, WEIGHT_FILES, PROCESSOR_FILES):
        if not any((path / name).is_file() for name in group):
            missing.append(" or ".join(group))
    if missing:
        raise S2SError(Problem("S2S-E131", f"{option}: the {what} folder lacks {', '.join(missing)} (a folder written by "
                               f"save_pretrained, e.g. a local copy of the model on the Hugging Face hub; nothing is "
                               f"downloaded)", file=str(path), expected=list(CONFIG_FILES + WEIGHT_FILES + PROCESSOR_FILES)))
    return path


def pick_device(device: str) -> str:
    """The torch device to run the models on; S2S-E901 for cuda without a CUDA device."""
    torch = _torch()
    if device == "cuda" and not torch.cuda.is_available():
        raise fail("S2S-E901", "--device cuda: no CUDA device is available to torch", actual=device)
    return device


class _LocalModel:
    """A processor and a model from a checked local folder, on a device."""

    what = option = processor_class = model_class = ""

    def __init__(self, path: Path, device: str = "cpu"):
        self._torch = _torch()
        import transformers

        path = check_model_folder(path, self.what, self.option)
        self.processor = getattr(transformers, self.processor_class).from_pretrained(path, local_files_only=True)
        self.model = getattr(transformers, self.model_class).from_pretrained(path, local_files_only=True).to(device).eval()
        self.device = device


class DepthModel(_LocalModel):
    """Relative inverse depth (disparity: larger = nearer, unknown scale and shift)."""

    what, option = "depth model", "--depth-model"
    processor_class, model_class = "AutoImageProcessor", "AutoModelForDepthEstimation"

    def predict(self, rgb: np.ndarray) -> np.ndarray:
        """Relative inverse depth of an image, upsampled (bicubic) to its size.

        Parameters
        ----------
        rgb : (H, W, 3) uint8
            sRGB.

        Returns
        -------
        (H, W) float32
            Disparity: larger = nearer, unknown scale and shift.
        """
        torch = self._torch
        inputs = self.processor(images=rgb, return_tensors="pt").to(self.device)
        with torch.inference_mode():
            out = self.model(**inputs).predicted_depth  # (1, h, w)
        up = torch.nn.functional.interpolate(out[:, None].float(), size=rgb.shape[:2], mode="bicubic", align_corners=False)
        return up[0, 0].cpu().numpy().astype(np.float32)


@dataclass
class Detection:
    """One detected box: its category, corners (x0, y0, x1, y1) in pixels and score."""

    category: str
    box_xyxy: tuple[float, float, float, float]  # pixels
    score: float


class Detector(_LocalModel):
    """Open-vocabulary boxes for category names (OWLv2 or any zero-shot detector
    with a grounded post-processing in transformers)."""

    what, option = "detector", "--detector"
    processor_class, model_class = "AutoProcessor", "AutoModelForZeroShotObjectDetection"

    def detect(self, rgb: np.ndarray, categories: list[str], threshold: float) -> list[Detection]:
        """Boxes of the named categories in an image, scores above threshold.

        Parameters
        ----------
        rgb : (H, W, 3) uint8
            sRGB.
        categories : list of str
            The names queried ("a photo of a {name}").
        threshold : float
            The lowest score kept, 0..1.

        Returns
        -------
        list of Detection
            Boxes clipped to the image, in pixels, at least DETECTION_MIN_BOX_PX a side.
        """
        torch = self._torch
        queries = [[f"a photo of a {c}" for c in categories]]
        inputs = self.processor(text=queries, images=rgb, return_tensors="pt", padding="max_length",
                                truncation=True).to(self.device)
        with torch.inference_mode():
            outputs = self.model(**inputs)
        h, w = rgb.shape[:2]
        # OWLv2 pads the image to a square: boxes are relative to the padded side.
        side = max(h, w)
        result = self.processor.post_process_grounded_object_detection(outputs, threshold=threshold,
                                                                       target_sizes=[(side, side)])[0]
        out = []
        for box, score, label in zip(result["boxes"].tolist(), result["scores"].tolist(), result["labels"].tolist()):
            x0, y0, x1, y1 = (float(np.clip(v, 0, lim)) for v, lim in zip(box, (w, h, w, h)))
            if x1 - x0 >= DETECTION_MIN_BOX_PX and y1 - y0 >= DETECTION_MIN_BOX_PX:
                out.append(Detection(categories[int(label)], (x0, y0, x1, y1), float(score)))
        return out


class Segmenter(_LocalModel):
    """SAM masks for boxes."""

    what, option = "segmenter", "--segmenter"
    processor_class, model_class = "SamProcessor", "SamModel"

    def masks(self, rgb: np.ndarray, boxes_xyxy: list[tuple[float, float, float, float]]) -> np.ndarray:
        """The best of SAM's three masks per box.

        Parameters
        ----------
        rgb : (H, W, 3) uint8
            sRGB.
        boxes_xyxy : list of (x0, y0, x1, y1)
            Boxes in pixels.

        Returns
        -------
        (N, H, W) bool
            One mask per box, row 0 = top.
        """
        torch = self._torch
        h, w = rgb.shape[:2]
        if not boxes_xyxy:
            return np.zeros((0, h, w), bool)
        inputs = self.processor(images=rgb, input_boxes=[[list(b) for b in boxes_xyxy]], return_tensors="pt").to(self.device)
        with torch.inference_mode():
            out = self.model(**inputs, multimask_output=True)
        masks = self.processor.image_processor.post_process_masks(out.pred_masks.cpu(), inputs["original_sizes"].cpu(),
                                                                  inputs["reshaped_input_sizes"].cpu())[0]
        best = out.iou_scores[0].cpu().argmax(dim=-1)  # (N,)
        return masks[torch.arange(len(best)), best].numpy().astype(bool)


class Inpainter:
    """A local diffusers inpainting pipeline (e.g. SDXL-Inpaint or SD-2 Inpainting,
    saved with save_pretrained) that paints the empty basemap under the objects."""

    def __init__(self, path: Path, device: str = "cpu", steps: int = 30, seed: int = 0):
        torch = _torch()
        try:
            import diffusers
            from diffusers import AutoPipelineForInpainting
        except ImportError as exc:
            raise fail("S2S-E130", f"--inpainter needs diffusers: {EXTRA}", actual=str(exc)) from None
        diffusers.utils.logging.set_verbosity_error()
        path = Path(path)
        if not (path / "model_index.json").is_file():
            raise fail("S2S-E131", "--inpainter: the folder lacks model_index.json (a diffusers pipeline written by "
                       "save_pretrained; nothing is downloaded)", file=str(path), expected=["model_index.json"])
        self.pipe = AutoPipelineForInpainting.from_pretrained(path, local_files_only=True).to(device)
        self.pipe.set_progress_bar_config(disable=True)
        self.device, self.steps, self.seed = device, steps, seed
        self._torch = torch

    def inpaint(self, rgb: np.ndarray, mask: np.ndarray, prompt: str) -> np.ndarray:
        """The masked pixels repainted, the others kept exactly.

        Parameters
        ----------
        rgb : (H, W, 3) uint8
            sRGB.
        mask : (H, W) bool
            The pixels to repaint.
        prompt : str
            What the pipeline paints.

        Returns
        -------
        (H, W, 3) uint8
            sRGB.
        """
        from PIL import Image

        h, w = rgb.shape[:2]
        scale = min(1.0, INPAINT_MAX_PX / max(h, w))
        ph, pw = max(8, int(h * scale) // 8 * 8), max(8, int(w * scale) // 8 * 8)  # the VAE wants multiples of 8
        image = Image.fromarray(rgb).resize((pw, ph), Image.Resampling.LANCZOS)
        mask_img = Image.fromarray(mask.astype(np.uint8) * 255).resize((pw, ph), Image.Resampling.NEAREST)
        generator = self._torch.Generator(device=self.device).manual_seed(self.seed)
        out = self.pipe(prompt=prompt, image=image, mask_image=mask_img, height=ph, width=pw,
                        num_inference_steps=self.steps, generator=generator, output_type="np").images[0]
        painted = np.asarray(Image.fromarray(np.rint(np.clip(out, 0, 1) * 255).astype(np.uint8)).resize((w, h), Image.Resampling.LANCZOS))
        return np.where(mask[..., None], painted, rgb)
