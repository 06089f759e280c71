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

void ChartWidget::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.setRenderHint(QPainter::Antialiasing);
  p.fillRect(rect(), Qt::white);
  const QRect plot = rect().adjusted(58, 24, -12, -40);
  p.setPen(Qt::black);
  p.drawText(QRect(0, 2, width(), 20), Qt::AlignCenter, title_);
  double x0 = std::numeric_limits<double>::max(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const ChartSeries& s : series_) {
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.y[i])) continue;
      x0 = std::min(x0, s.x[i]), x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, s.y[i]), y1 = std::max(y1, s.y[i]);
      if (i < s.y_upper.size() && std::isfinite(s.y_upper[i])) y1 = std::max(y1, s.y_upper[i]);
    }
  }
  p.drawRect(plot);
  p.drawText(QRect(plot.left(), height() - 18, plot.width(), 16), Qt::AlignCenter, x_title_);
  p.save();
  p.translate(12, plot.center().y());
  p.rotate(-90);
  p.drawText(QRect(-plot.height() / 2, -10, plot.height(), 16), Qt::AlignCenter, y_title_);
  p.restore();
  if (x0 > x1) {
    p.drawText(plot, Qt::AlignCenter, "no measured frame yet");
    return;
  }
  if (x1 - x0 < 1e-9) x0 -= 1., x1 += 1.;
  const double pad = std::max(0.05 * (y1 - y0), 0.05);
  y0 -= pad, y1 += pad;
  const auto px = [&](double x) { return plot.left() + (x - x0) / (x1 - x0) * plot.width(); };
  const auto py = [&](double y) { return plot.bottom() - (y - y0) / (y1 - y0) * plot.height(); };
  QFont small = p.font();
  small.setPointSizeF(small.pointSizeF() * 0.85);
  p.setFont(small);
  p.setPen(QColor(210, 210, 210));
  for (double t : Ticks(y0, y1)) p.drawLine(QPointF(plot.left(), py(t)), QPointF(plot.right(), py(t)));
  p.setPen(Qt::black);
  for (double t : Ticks(y0, y1)) {
    p.drawText(QRectF(0, py(t) - 8, plot.left() - 4, 16), Qt::AlignRight | Qt::AlignVCenter,
               QString::number(t, 'g', 6));
  }
  for (double t : Ticks(x0, x1)) {
    p.drawText(QRectF(px(t) - 40, plot.bottom() + 2, 80, 16), Qt::AlignCenter,
               QString::number(t, 'g', 6));
  }
  p.setClipRect(plot.adjusted(1, 1, -1, -1));
  int legend_y = plot.top() + 4;
  for (const ChartSeries& s : series_) {
    const bool dim = std::find(dimmed_.begin(), dimmed_.end(), s.name) != dimmed_.end();
    QColor c(s.rgb[0], s.rgb[1], s.rgb[2]);
    if (dim) c.setAlpha(80);
    p.setPen(QPen(c, 2.));
    p.setBrush(c);
    if (s.style == ChartStyle::kBand && s.y_upper.size() == s.y.size() && !s.x.empty()) {
      // The area between y and y_upper (issue 19's +-2 sigma), translucent, no outline.
      QPolygonF area;
      for (std::size_t i = 0; i < s.x.size(); ++i) area << QPointF(px(s.x[i]), py(s.y_upper[i]));
      for (std::size_t i = s.x.size(); i-- > 0;) area << QPointF(px(s.x[i]), py(s.y[i]));
      c.setAlpha(dim ? 30 : 70);
      p.setPen(Qt::NoPen);
      p.setBrush(c);
      p.drawPolygon(area);
      p.fillRect(QRectF(plot.right() - 110, legend_y + 2, 18, 8), c);
      p.setPen(Qt::black);
      p.drawText(plot.right() - 88, legend_y + 11, QString::fromStdString(s.name));
      legend_y += 16;
      continue;
    }
    QPainterPath path;
    bool started = false;
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.y[i])) continue;
      const QPointF q(px(s.x[i]), py(s.y[i]));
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
    p.drawLine(plot.right() - 110, legend_y + 6, plot.right() - 92, legend_y + 6);
    p.setPen(Qt::black);
    p.drawText(plot.right() - 88, legend_y + 11, QString::fromStdString(s.name));
    legend_y += 16;
  }
  if (cursor_x_ >= 0.) {
    p.setPen(QPen(QColor(40, 40, 40), 1., Qt::DashLine));
    p.drawLine(QPointF(px(cursor_x_), plot.top()), QPointF(px(cursor_x_), plot.bottom()));
  }
}

}  // namespace tubescope::console
