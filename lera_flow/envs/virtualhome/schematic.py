"""A schematic picture of a VirtualHome state, drawn with Pillow from the graph.

The simulator has no geometry and no renderer, so image-taking stages get this
diagram instead: one box per room, the relevant containers as labelled boxes
with their states, the task object and the agent (with what it holds). The
picture says "schematic, not a camera image" in its title and in ``Image.label``.
"""

from __future__ import annotations

import io
from functools import lru_cache

from PIL import Image as PILImage
from PIL import ImageDraw, ImageFont

from lera_flow.envs.virtualhome.observation import object_location, relevant_containers
from lera_flow.envs.virtualhome.state_view import StateView
from lera_flow.messages import Image

SCHEMATIC_LABEL = "schematic, not a camera image"
WIDTH, HEIGHT = 640, 480
_TITLE_H = 28


@lru_cache(maxsize=2)
def _font(size: int) -> ImageFont.ImageFont | ImageFont.FreeTypeFont:
    return ImageFont.load_default(size=size)


def _state_colour(states: tuple[str, ...]) -> tuple[str, str]:
    """(fill, outline): open -> pale yellow, switched on -> red outline, else grey."""
    fill = "#fff3b0" if "open" in states else "#d9d9d9"
    outline = "#d62728" if "switched on" in states else "#444444"
    return fill, outline


def _short(states: tuple[str, ...]) -> str:
    """``closed, switched off, plugged in`` -> ``closed, off`` (the picture's short form)."""
    words = {"switched on": "ON", "switched off": "off", "plugged in": "", "unplugged": "UNPLUGGED"}
    return ", ".join(w for w in (words.get(s, s) for s in states) if w)


def draw_schematic(
    view: StateView, *, object_id: int, container_ids: list[int], names: dict[int, str]
) -> Image:
    """The diagram as a PNG ``Image`` labelled ``schematic, not a camera image``."""
    img = PILImage.new("RGB", (WIDTH, HEIGHT), "white")
    draw = ImageDraw.Draw(img)
    small, body = _font(11), _font(13)
    draw.rectangle((0, 0, WIDTH, _TITLE_H), fill="#222222")
    draw.text((8, 6), f"VirtualHome scene graph - {SCHEMATIC_LABEL}", fill="white", font=body)

    by_room: dict[int | None, list] = {}
    for line in relevant_containers(view, container_ids, object_id):
        room = view.room_of(line.node.id)
        by_room.setdefault(room.id if room else None, []).append(line)
    rooms = view.rooms()
    # the room with the most containers (the kitchen) gets the wide bottom row
    busiest = max(rooms, key=lambda r: (len(by_room.get(r.id, [])), -r.id)) if rooms else None
    others = [r for r in rooms if busiest is None or r.id != busiest.id]
    top_h = 130 if others else 0
    boxes: dict[int, list[int]] = {}
    for i, room in enumerate(others):
        w = WIDTH // len(others)
        boxes[room.id] = [i * w + 4, _TITLE_H + 4, (i + 1) * w - 4, _TITLE_H + top_h - 4]
    if busiest is not None:
        boxes[busiest.id] = [4, _TITLE_H + top_h + 4, WIDTH - 4, HEIGHT - 4]
    for room in rooms:
        x0, y0, x1, y1 = boxes[room.id]
        draw.rectangle((x0, y0, x1, y1), outline="#1f77b4", width=2)
        draw.text((x0 + 6, y0 + 4), room.name, fill="#1f77b4", font=body)
        boxes[room.id].append(y0 + 22)

    def next_row(room_id: int | None, height: int) -> tuple[int, int, int] | None:
        """The next free row of a room's box; None when the room is unknown or its box is full."""
        if room_id not in boxes:
            return None
        box = boxes[room_id]
        y = box[4]
        if y + height > box[3] - 4:
            return None
        box[4] = y + height + 4
        return box[0] + 8, y, box[2] - 8

    for room_id, lines in by_room.items():
        for pair_start in range(0, len(lines), 2):
            slot = next_row(room_id, 30)
            if slot is None:
                if room_id in boxes:  # the box is full: say how many are not drawn
                    x0, _, _, y1 = boxes[room_id][:4]
                    draw.text((x0 + 8, y1 - 16), f"+{len(lines) - pair_start} more (see the text)", fill="#555555",
                              font=small)
                break
            x0, y, x1 = slot
            half = (x1 - x0 - 6) // 2
            for k, line in enumerate(lines[pair_start : pair_start + 2]):
                bx = x0 + k * (half + 6)
                fill, outline = _state_colour(line.states)
                draw.rectangle((bx, y, bx + half, y + 30), fill=fill, outline=outline, width=2)
                alias = f" ({names[line.node.id]})" if line.node.id in names else ""
                draw.text((bx + 4, y + 2), f"{line.node.name}{alias}", fill="black", font=small)
                inside = f"; has {', '.join(line.contents)}" if line.contents else ""
                draw.text((bx + 4, y + 16), _short(line.states) + inside, fill="#333333", font=small)

    held = view.held()
    agent_room = view.room_of(view.character_id)
    slot = next_row(agent_room.id if agent_room else None, 20)
    if slot is not None:
        x0, y, _ = slot
        draw.ellipse((x0, y + 2, x0 + 16, y + 18), fill="#2ca02c", outline="black")
        holding = ", ".join(n.name for n in held) if held else "nothing"
        draw.text((x0 + 22, y + 4), f"agent, holding {holding}", fill="black", font=small)

    obj = view.node(object_id)
    if obj is not None and not view.is_held(object_id):
        room = view.room_of(object_id)
        slot = next_row(room.id if room else None, 20)
        if slot is not None:
            x0, y, _ = slot
            draw.rectangle((x0, y + 3, x0 + 14, y + 17), fill="#ff7f0e", outline="black")
            draw.text((x0 + 22, y + 4), f"{obj.name}: {object_location(view, object_id)}", fill="black", font=small)

    buf = io.BytesIO()
    img.save(buf, format="PNG")
    return Image(png=buf.getvalue(), label=SCHEMATIC_LABEL)
