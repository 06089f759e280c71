#include "app/console/chart_widget.h"

#include <QPainter>
#include <QPainterPath>

#include <algorithm>
#include <cmath>
#include <limits>

namespace tubescope::console {
namespace {

// About five round tick values over [lo, hi].
std::vector<double> Ticks(double lo, double hi) {
  const double span = hi - lo;
  if (!(span > 0.)) return {lo};
  const double raw = span / 5., mag = std::pow(10., std::floor(std::log10(raw)));
  const double step = raw / mag < 2. ? 2. * mag : raw / mag < 5. ? 5. * mag : 10. * mag;
  std::vector<double> t;
  for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9 * span; v += step) t.push_back(v);
  return t;
}

}  // namespace

ChartWidget::ChartWidget(QString title, QString x_title, QString y_title, QWidget* parent)
    : QWidget(parent),
      title_(std::move(title)),
      x_title_(std::move(x_title)),
      y_title_(std::move(y_title)) {
  setMinimumSize(260, 160);
}

void ChartWidget::SetSeries(std::vector<ChartSeries> series, std::vector<std::string> dimmed,
                            double cursor_x) {
  series_ = std::move(series);
  dimmed_ = std::move(dimmed);
  cursor_x_ = cursor_x;
  update();
}

namespace {

// The data's extent over all series (the bands' upper edges included); x0 > x1 when empty.
struct PlotMap {
  QRect plot;
  double x0 = std::numeric_limits<double>::max(), x1 = -x0, y0 = x0, y1 = -x0;
  double X(double x) const { return plot.left() + (x - x0) / (x1 - x0) * plot.width(); }
  double Y(double y) const { return plot.bottom() - (y - y0) / (y1 - y0) * plot.height(); }
};

PlotMap DataExtent(const std::vector<ChartSeries>& series, const QRect& plot) {
  PlotMap m;
  m.plot = plot;
  for (const ChartSeries& s : series) {
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.y[i])) continue;
      m.x0 = std::min(m.x0, s.x[i]), m.x1 = std::max(m.x1, s.x[i]);
      m.y0 = std::min(m.y0, s.y[i]), m.y1 = std::max(m.y1, s.y[i]);
      if (i < s.y_upper.size() && std::isfinite(s.y_upper[i])) m.y1 = std::max(m.y1, s.y_upper[i]);
    }
  }
  return m;
}

// The grid lines and tick labels of both axes (in a smaller font, left set on `p`).
void DrawTicks(QPainter& p, const PlotMap& m) {
  QFont small = p.font();
  small.setPointSizeF(small.pointSizeF() * 0.85);
  p.setFont(small);
  p.setPen(QColor(210, 210, 210));
  for (double t : Ticks(m.y0, m.y1)) {
    p.drawLine(QPointF(m.plot.left(), m.Y(t)), QPointF(m.plot.right(), m.Y(t)));
  }
  p.setPen(Qt::black);
  for (double t : Ticks(m.y0, m.y1)) {
    p.drawText(QRectF(0, m.Y(t) - 8, m.plot.left() - 4, 16), Qt::AlignRight | Qt::AlignVCenter,
               QString::number(t, 'g', 6));
  }
  for (double t : Ticks(m.x0, m.x1)) {
    p.drawText(QRectF(m.X(t) - 40, m.plot.bottom() + 2, 80, 16), Qt::AlignCenter,
               QString::number(t, 'g', 6));
  }
}

// The area between y and y_upper (a +-2 sigma band), translucent, no outline; its legend entry.
void DrawBand(QPainter& p, const PlotMap& m, const ChartSeries& s, QColor c, bool dim,
              int legend_y) {
  QPolygonF area;
  for (std::size_t i = 0; i < s.x.size(); ++i) area << QPointF(m.X(s.x[i]), m.Y(s.y_upper[i]));
  for (std::size_t i = s.x.size(); i-- > 0;) area << QPointF(m.X(s.x[i]), m.Y(s.y[i]));
  c.setAlpha(dim ? 30 : 70);
  p.setPen(Qt::NoPen);
  p.setBrush(c);
  p.drawPolygon(area);
  p.fillRect(QRectF(m.plot.right() - 110, legend_y + 2, 18, 8), c);
  p.setPen(Qt::black);
  p.drawText(m.plot.right() - 88, legend_y + 11, QString::fromStdString(s.name));
}

// A line (or markers) through the finite points; its legend entry.
void DrawCurve(QPainter& p, const PlotMap& m, const ChartSeries& s, int legend_y) {
  QPainterPath path;
  bool started = false;
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    if (!std::isfinite(s.y[i])) continue;
    const QPointF q(m.X(s.x[i]), m.Y(s.y[i]));
    if (s.style == ChartStyle::kMarkers) {
      p.drawEllipse(q, 3., 3.);
    } else if (!started) {
      path.moveTo(q);
      started = true;
    } else {
      path.lineTo(q);
    }
  }
  p.setBrush(Qt::NoBrush);
  p.drawPath(path);
  p.drawLine(m.plot.right() - 110, legend_y + 6, m.plot.right() - 92, legend_y + 6);
  p.setPen(Qt::black);
  p.drawText(m.plot.right() - 88, legend_y + 11, QString::fromStdString(s.name));
}

}  // namespace

void ChartWidget::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.setRenderHint(QPainter::Antialiasing);
  p.fillRect(rect(), Qt::white);
  const QRect plot = rect().adjusted(58, 24, -12, -40);
  p.setPen(Qt::black);
  p.drawText(QRect(0, 2, width(), 20), Qt::AlignCenter, title_);
  PlotMap m = DataExtent(series_, plot);
  p.drawRect(plot);
  p.drawText(QRect(plot.left(), height() - 18, plot.width(), 16), Qt::AlignCenter, x_title_);
  p.save();
  p.translate(12, plot.center().y());
  p.rotate(-90);
  p.drawText(QRect(-plot.height() / 2, -10, plot.height(), 16), Qt::AlignCenter, y_title_);
  p.restore();
  if (m.x0 > m.x1) {
    p.drawText(plot, Qt::AlignCenter, "no measured frame yet");
    return;
  }
  if (m.x1 - m.x0 < 1e-9) m.x0 -= 1., m.x1 += 1.;
  const double pad = std::max(0.05 * (m.y1 - m.y0), 0.05);
  m.y0 -= pad, m.y1 += pad;
  DrawTicks(p, m);
  p.setClipRect(plot.adjusted(1, 1, -1, -1));
  int legend_y = plot.top() + 4;
  for (const ChartSeries& s : series_) {
    const bool dim = std::find(dimmed_.begin(), dimmed_.end(), s.name) != dimmed_.end();
    QColor c(s.rgb[0], s.rgb[1], s.rgb[2]);
    if (dim) c.setAlpha(80);
    p.setPen(QPen(c, 2.));
    p.setBrush(c);
    if (s.style == ChartStyle::kBand && s.y_upper.size() == s.y.size() && !s.x.empty()) {
      DrawBand(p, m, s, c, dim, legend_y);
    } else {
      DrawCurve(p, m, s, legend_y);
    }
    legend_y += 16;
  }
  if (cursor_x_ >= 0.) {
    p.setPen(QPen(QColor(40, 40, 40), 1., Qt::DashLine));
    p.drawLine(QPointF(m.X(cursor_x_), plot.top()), QPointF(m.X(cursor_x_), plot.bottom()));
  }
}

}  // namespace tubescope::console
