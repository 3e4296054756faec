"""Tiny randomly initialised models built from configs, saved with save_pretrained
the way real checkpoints are (as transformers' own tests do): they run the real
loading and inference code in seconds on the CPU. Their outputs are noise."""
from __future__ import annotations

from pathlib import Path


def _clip_tokenizer(folder: Path):
    """A byte-level CLIP tokenizer with no merges: every byte is a token."""
    from transformers import CLIPTokenizer
    from transformers.convert_slow_tokenizer import bytes_to_unicode

    chars = list(bytes_to_unicode().values())
    vocab = {c: i for i, c in enumerate(chars)}
    vocab.update({c + "</w>": i + len(chars) for i, c in enumerate(chars)})
    vocab["<|startoftext|>"] = len(vocab)
    vocab["<|endoftext|>"] = len(vocab)
    return CLIPTokenizer(vocab=vocab, merges=[], model_max_length=16), vocab


def build_tiny_models(root: Path, seed: int = 0) -> dict[str, Path]:
    import torch
    from transformers import (
        DepthAnythingConfig,
        DepthAnythingForDepthEstimation,
        Dinov2Config,
        DPTImageProcessor,
        Owlv2Config,
        Owlv2ForObjectDetection,
        Owlv2ImageProcessor,
        Owlv2Processor,
        SamConfig,
        SamImageProcessor,
        SamModel,
        SamProcessor,
    )

    torch.manual_seed(seed)
    paths = {name: root / name for name in ("depth", "detector", "segmenter")}
    for p in paths.values():
        p.mkdir(parents=True, exist_ok=True)

    backbone = Dinov2Config(hidden_size=32, num_hidden_layers=4, num_attention_heads=2, intermediate_size=64,
                            image_size=56, patch_size=14, out_features=["stage1", "stage2", "stage3", "stage4"],
                            reshape_hidden_states=False)
    depth_cfg = DepthAnythingConfig(backbone_config=backbone, reassemble_hidden_size=32, patch_size=14,
                                    fusion_hidden_size=32, neck_hidden_sizes=[16, 16, 32, 32], head_hidden_size=16)
    DepthAnythingForDepthEstimation(depth_cfg).save_pretrained(paths["depth"])
    DPTImageProcessor(size={"height": 112, "width": 112}, keep_aspect_ratio=True, ensure_multiple_of=14,
                      do_pad=False).save_pretrained(paths["depth"])

    sam_cfg = SamConfig(
        vision_config=dict(hidden_size=32, num_hidden_layers=2, num_attention_heads=2, intermediate_size=64, image_size=128,
                           patch_size=16, output_channels=32, global_attn_indexes=[1], window_size=4, mlp_dim=64,
                           num_pos_feats=16),
        prompt_encoder_config=dict(hidden_size=32, image_size=128, patch_size=16, mask_input_channels=4, num_point_embeddings=4),
        mask_decoder_config=dict(hidden_size=32, num_hidden_layers=2, num_attention_heads=2, mlp_dim=64, iou_head_hidden_dim=32))
    SamModel(sam_cfg).save_pretrained(paths["segmenter"])
    SamProcessor(SamImageProcessor(size={"longest_edge": 128}, pad_size={"height": 128, "width": 128},
                                   mask_size={"longest_edge": 32}, mask_pad_size={"height": 32, "width": 32})).save_pretrained(paths["segmenter"])

    tokenizer, vocab = _clip_tokenizer(paths["detector"])
    owl_cfg = Owlv2Config(
        text_config=dict(hidden_size=32, intermediate_size=64, num_attention_heads=2, num_hidden_layers=2, vocab_size=len(vocab),
                         max_position_embeddings=16, bos_token_id=vocab["<|startoftext|>"], eos_token_id=vocab["<|endoftext|>"],
                         pad_token_id=vocab["<|endoftext|>"]),
        vision_config=dict(hidden_size=32, intermediate_size=64, num_attention_heads=2, num_hidden_layers=2, image_size=64, patch_size=16),
        projection_dim=32)
    Owlv2ForObjectDetection(owl_cfg).save_pretrained(paths["detector"])
    Owlv2Processor(Owlv2ImageProcessor(size={"height": 64, "width": 64}), tokenizer).save_pretrained(paths["detector"])
    return paths


def fit_tiny_depth(folder: Path, rgb, disparity, steps: int = 150, seed: int = 0) -> None:
    """Fit the tiny depth model to one image's disparity (Adam, MSE on the processor's
    input size) and save it back: a real, if tiny, trained model whose output is
    meaningful enough for the compiler to calibrate."""
    import numpy as np
    import torch
    from transformers import AutoImageProcessor, AutoModelForDepthEstimation

    torch.manual_seed(seed)
    processor = AutoImageProcessor.from_pretrained(folder)
    model = AutoModelForDepthEstimation.from_pretrained(folder)
    x = processor(images=rgb, return_tensors="pt")["pixel_values"]
    d = np.nan_to_num(disparity, nan=float(np.nanmin(disparity)))
    d = (d - d.mean()) / (d.std() + 1e-9)
    target = torch.nn.functional.interpolate(torch.tensor(d, dtype=torch.float32)[None, None], size=x.shape[-2:],
                                             mode="bilinear", align_corners=False)[:, 0]
    opt = torch.optim.Adam(model.parameters(), lr=3e-3)
    model.train()
    for _ in range(steps):
        opt.zero_grad()
        out = model(pixel_values=x).predicted_depth
        loss = torch.nn.functional.mse_loss(out, target + 3.0)  # the head ends in a ReLU: keep the target positive
        loss.backward()
        opt.step()
    model.eval().save_pretrained(folder)


def build_tiny_inpainter(folder: Path, seed: int = 0) -> Path:
    """A tiny Stable-Diffusion inpainting pipeline (UNet with 9 input channels, VAE,
    CLIP text encoder, DDIM), as diffusers' own tests build theirs."""
    import torch
    from diffusers import AutoencoderKL, DDIMScheduler, StableDiffusionInpaintPipeline, UNet2DConditionModel
    from transformers import CLIPTextConfig, CLIPTextModel, CLIPTokenizer

    torch.manual_seed(seed)
    unet = UNet2DConditionModel(block_out_channels=(32, 64), layers_per_block=1, sample_size=32, in_channels=9,
                                out_channels=4, down_block_types=("DownBlock2D", "CrossAttnDownBlock2D"),
                                up_block_types=("CrossAttnUpBlock2D", "UpBlock2D"), cross_attention_dim=32)
    vae = AutoencoderKL(block_out_channels=[32, 64], in_channels=3, out_channels=3, latent_channels=4,
                        down_block_types=["DownEncoderBlock2D", "DownEncoderBlock2D"],
                        up_block_types=["UpDecoderBlock2D", "UpDecoderBlock2D"])
    tokenizer, vocab = _clip_tokenizer(folder)
    tokenizer = CLIPTokenizer(vocab=vocab, merges=[], model_max_length=77)
    text = CLIPTextModel(CLIPTextConfig(bos_token_id=vocab["<|startoftext|>"], eos_token_id=vocab["<|endoftext|>"],
                                        pad_token_id=vocab["<|endoftext|>"], hidden_size=32, intermediate_size=37,
                                        num_attention_heads=4, num_hidden_layers=2, vocab_size=len(vocab)))
    pipe = StableDiffusionInpaintPipeline(unet=unet, vae=vae, text_encoder=text, tokenizer=tokenizer, scheduler=DDIMScheduler(steps_offset=1),
                                          safety_checker=None, feature_extractor=None, requires_safety_checker=False)
    pipe.save_pretrained(folder)
    return folder
